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
from zerog.bench.report_folder import MARKER, claim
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
