"""The bench's report folder never loses a user's file: it writes a new or empty folder, or
replaces its own previous report whole when asked; it refuses a folder of someone else's files,
a report with foreign files in it and symbolic links; a failed or interrupted run leaves the
folder as it was. And the bench's input files are read without hanging or filling memory."""

import json
import os
from pathlib import Path

import pytest

import zerog.bench as bench
from zerog.bench import BenchError, main
from zerog.bench.report_folder import MARKER, PublishError, claim
from zerog.bench.text_file import read_text_file

SHORT = ["--duration", "2", "--excitation-iterations", "2", "--excitation-fundamental", "1.0"]
ONE_RUN = SHORT + ["--controllers", "pd+", "--mode", "ground", "--no-figures"]


def tree(folder: Path) -> dict:
    """relative path -> bytes of every file below ``folder`` (links as their target text)."""
    out = {}
    for root, _, files in os.walk(folder):
        for f in files:
            p = Path(root) / f
            out[str(p.relative_to(folder))] = os.readlink(p) if p.is_symlink() else p.read_bytes()
    return out


def fake_report(folder: Path, files=("report.md", "summary.json", "records/a.mcap")) -> None:
    """A folder as a zerog run leaves it: its files and the marker listing them."""
    listed = set()
    for f in files:
        (folder / f).parent.mkdir(parents=True, exist_ok=True)
        (folder / f).write_text("old " + f)
        listed.add(f)
        if "/" in f:
            listed.add(f.split("/")[0] + "/")
    (folder / MARKER).write_text(json.dumps({"kind": "zerog bench report", "files": sorted(listed)}))


def publish_new(target: Path, overwrite: bool = False) -> list:
    folder = claim(target, overwrite, BenchError)
    (folder.staging / "records").mkdir()
    (folder.staging / "records" / "b.mcap").write_text("new")
    (folder.staging / "report.md").write_text("new report")
    warnings: list = []
    folder.publish(warnings.append)
    return warnings


def leftovers(parent: Path) -> list:
    return [p.name for p in parent.iterdir() if ".zerog-" in p.name]


def test_a_new_folder_gets_the_report_and_its_marker(tmp_path):
    target = tmp_path / "deep" / "report"
    assert publish_new(target) == []
    marker = json.loads((target / MARKER).read_text())
    assert marker["kind"] == "zerog bench report"
    assert sorted(marker["files"]) == ["records/", "records/b.mcap", "report.md"]
    assert leftovers(target.parent) == []


def test_an_empty_folder_is_used(tmp_path):
    target = tmp_path / "empty"
    target.mkdir()
    publish_new(target)
    assert (target / "report.md").read_text() == "new report"


def test_a_folder_of_the_users_files_is_refused_and_untouched(tmp_path):
    target = tmp_path / "mine"
    (target / "records").mkdir(parents=True)
    (target / "records" / "flight.mcap").write_bytes(b"precious")
    (target / "figures").mkdir()
    (target / "figures" / "plot.png").write_bytes(b"precious too")
    before = tree(target)
    for overwrite in (False, True):
        with pytest.raises(BenchError, match="not a zerog bench report"):
            claim(target, overwrite, BenchError)
    assert tree(target) == before
    assert leftovers(tmp_path) == []


def test_a_previous_report_is_replaced_only_when_asked(tmp_path):
    target = tmp_path / "report"
    target.mkdir()
    fake_report(target)
    before = tree(target)
    with pytest.raises(BenchError, match="--overwrite"):
        claim(target, False, BenchError)
    assert tree(target) == before
    assert publish_new(target, overwrite=True) == []
    assert tree(target).keys() == {"report.md", "records/b.mcap", MARKER}
    assert leftovers(tmp_path) == []


def test_a_report_holding_foreign_files_is_refused_even_with_overwrite(tmp_path):
    target = tmp_path / "report"
    target.mkdir()
    fake_report(target)
    (target / "records" / "my_own.mcap").write_bytes(b"not zerog's")
    before = tree(target)
    with pytest.raises(BenchError, match="records/my_own.mcap"):
        claim(target, True, BenchError)
    assert tree(target) == before


def test_links_are_never_followed(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "keep.mcap").write_bytes(b"outside --out")
    # --out itself a link
    link = tmp_path / "link"
    link.symlink_to(outside, target_is_directory=True)
    with pytest.raises(BenchError, match="symbolic link"):
        claim(link, True, BenchError)
    # a report whose records/ is a link out of it (as a marker listing records/ would allow)
    target = tmp_path / "report"
    target.mkdir()
    fake_report(target, files=("report.md",))
    (target / "records").symlink_to(outside, target_is_directory=True)
    marker = json.loads((target / MARKER).read_text())
    marker["files"] += ["records/", "records/keep.mcap"]
    (target / MARKER).write_text(json.dumps(marker))
    with pytest.raises(BenchError, match="'records'"):
        claim(target, True, BenchError)
    assert (outside / "keep.mcap").read_bytes() == b"outside --out"


def test_a_file_added_to_the_old_report_during_the_run_is_kept(tmp_path):
    target = tmp_path / "report"
    target.mkdir()
    fake_report(target)
    folder = claim(target, True, BenchError)
    (target / "records" / "late.mcap").write_bytes(b"added meanwhile")
    (folder.staging / "report.md").write_text("new")
    warnings: list = []
    folder.publish(warnings.append)
    assert len(warnings) == 1 and "kept in" in warnings[0]
    kept = Path(warnings[0].split("kept in ")[1].strip("'"))
    assert (kept / "records" / "late.mcap").read_bytes() == b"added meanwhile"
    assert not (kept / "report.md").exists()  # zerog's own old file is gone
    assert tree(target).keys() == {"report.md", MARKER}


def test_a_failed_run_leaves_the_folder_as_it_was(tmp_path, monkeypatch):
    target = tmp_path / "report"
    target.mkdir()
    fake_report(target)
    before = tree(target)

    def fails(prepared, progress):
        (prepared.folder.staging / "records" / "half.mcap").parent.mkdir(exist_ok=True)
        (prepared.folder.staging / "records" / "half.mcap").write_bytes(b"half")
        raise KeyboardInterrupt

    monkeypatch.setattr(bench, "run_bench", fails)
    with pytest.raises(KeyboardInterrupt):
        bench.run(bench.BenchOptions(out=target, overwrite=True, duration=2.0), progress=lambda _: None)
    assert tree(target) == before
    assert leftovers(tmp_path) == []


def test_the_bench_reruns_over_its_own_report_only_with_overwrite(tmp_path, capsys):
    out = tmp_path / "report"
    assert main(ONE_RUN + ["--out", str(out)]) == 0
    first = tree(out)
    assert main(ONE_RUN + ["--out", str(out), "--seed", "3"]) == 2
    assert "pass --overwrite" in capsys.readouterr().err
    assert tree(out) == first
    assert main(ONE_RUN + ["--out", str(out), "--seed", "3", "--overwrite"]) == 0
    second = tree(out)
    assert second.keys() == first.keys()
    assert second["summary.json"] != first["summary.json"]
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("kind", ["str", "bytes", "pathlike"])
def test_input_files_accept_every_python_path_type(tmp_path, kind):
    p = tmp_path / "g.toml"
    p.write_text("[design]\n")
    path = {"str": str(p), "bytes": os.fsencode(str(p)), "pathlike": p}[kind]
    assert read_text_file(path, "gains file", BenchError, 100) == "[design]\n"


def test_input_files_that_are_not_regular_are_named_not_read(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    cases = {tmp_path: "is a folder", fifo: "is a FIFO", Path("/dev/zero"): "is a character device"}
    for path, words in cases.items():
        with pytest.raises(BenchError, match=words):
            read_text_file(path, "URDF", BenchError, 2**20)
    big = tmp_path / "big.urdf"
    with open(big, "wb") as f:
        f.truncate(2**20 + 1)  # sparse: no disk used
    with pytest.raises(BenchError, match="larger than 1 MiB"):
        read_text_file(big, "URDF", BenchError, 2**20)


def test_a_forged_marker_names_nothing_outside_the_folder(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "thesis.md").write_text("precious too")
    target = tmp_path / "sub" / "report"
    target.mkdir(parents=True)
    fake_report(target, files=("report.md",))
    marker = json.loads((target / MARKER).read_text())
    marker["files"] += ["../../victim.txt", str(elsewhere / "thesis.md"), "../", "./report.md", "a/../../x"]
    (target / MARKER).write_text(json.dumps(marker))
    publish_new(target, overwrite=True)
    assert victim.read_text() == "precious"
    assert (elsewhere / "thesis.md").read_text() == "precious too"
    assert tree(target).keys() == {"report.md", "records/b.mcap", MARKER}


def test_a_folder_swapped_for_a_link_during_the_run_leads_nowhere(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    (data / "a.mcap").write_bytes(b"the user's, outside --out")
    target = tmp_path / "report"
    target.mkdir()
    fake_report(target)  # holds records/a.mcap
    folder = claim(target, True, BenchError)
    # During the run: records/ replaced by a link to the user's data.
    for f in (target / "records").iterdir():
        f.unlink()
    (target / "records").rmdir()
    (target / "records").symlink_to(data, target_is_directory=True)
    (folder.staging / "report.md").write_text("new")
    warnings: list = []
    folder.publish(warnings.append)
    assert (data / "a.mcap").read_bytes() == b"the user's, outside --out"
    assert len(warnings) == 1  # the link is kept, aside, and said so
    assert (target / "report.md").read_text() == "new"


def test_the_target_swapped_for_a_link_during_the_run_is_not_entered(tmp_path):
    target = tmp_path / "report"
    target.mkdir()
    fake_report(target)
    folder = claim(target, True, BenchError)
    keep = tmp_path / "keep"
    target.rename(keep)
    target.symlink_to(keep, target_is_directory=True)
    (folder.staging / "report.md").write_text("new")
    before = tree(keep)
    with pytest.raises(PublishError, match="no longer a folder: the new report is kept in"):
        folder.publish(lambda _: None)
    assert tree(keep) == before
    assert (folder.staging / "report.md").read_text() == "new"


def test_a_file_written_into_the_empty_target_during_the_run_is_kept(tmp_path):
    target = tmp_path / "empty"
    target.mkdir()
    folder = claim(target, False, BenchError)
    (target / "mine.txt").write_text("the user's")
    (folder.staging / "report.md").write_text("new")
    with pytest.raises(PublishError, match="changed during the run"):
        folder.publish(lambda _: None)
    assert (target / "mine.txt").read_text() == "the user's"
    assert (folder.staging / "report.md").read_text() == "new"


def test_a_previous_report_removed_during_the_run_is_simply_replaced(tmp_path):
    target = tmp_path / "report"
    target.mkdir()
    fake_report(target)
    folder = claim(target, True, BenchError)
    target.rename(tmp_path / "moved-by-the-user")
    (folder.staging / "report.md").write_text("new")
    folder.publish(lambda _: None)
    assert (target / "report.md").read_text() == "new"
    assert (tmp_path / "moved-by-the-user" / "report.md").read_text() == "old report.md"
    assert leftovers(tmp_path) == []


def test_a_damaged_or_hostile_marker_is_no_marker(tmp_path):
    for body in ("[" * 200_000, "{", json.dumps({"kind": "zerog bench report", "files": "all"}), "x" * (2**20 + 1)):
        target = tmp_path / f"report{len(body)}"
        target.mkdir()
        (target / "report.md").write_text("old")
        (target / MARKER).write_text(body)
        with pytest.raises(BenchError, match="not a zerog bench report"):
            claim(target, True, BenchError)


def test_the_report_gets_the_permissions_a_new_folder_would(tmp_path):
    target = tmp_path / "report"
    publish_new(target)
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o777 & ~umask
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o2775)
    publish_new(shared)
    assert shared.stat().st_mode & 0o7777 == 0o2775


def test_a_long_folder_name_is_no_problem(tmp_path):
    target = tmp_path / ("r" * 250)
    publish_new(target)
    assert (target / "report.md").exists()


def test_the_current_folder_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for out in (".", "..", str(tmp_path)):
        with pytest.raises(BenchError, match="current folder"):
            claim(Path(out), True, BenchError)
    with pytest.raises(BenchError, match="output folder: expected a path, got an empty one"):
        bench.prepare(bench.BenchOptions(out=""))
