"""The results table read back on ``--resume`` is outside data: a damaged, hand-edited or
swapped ``results.csv`` is refused in one line or its nonsense rows are ignored with a
warning naming them, never used; a link or a FIFO in its place is neither read nor written
through. No Ray, no simulation."""

import math
import os

import pytest

from zerog.campaign.executor import LOST
from zerog.campaign.results import ResultsTable, usable_rows

COLUMNS = ["scenario", "plant", "controller", "mode", "status", "error", "plant_seed", "payload_mass", "worst_error"]
HEADER = ",".join(COLUMNS) + "\n"
GOOD = "nominal,0,pd_plus,ground,ok,,11,0.0,0.5\n"


def expected(row):
    """This campaign: scenario nominal, controller pd_plus, both modes; plant i's seed is 11 + i."""
    if row["scenario"] != "nominal" or row["controller"] != "pd_plus" or row["mode"] not in ("ground", "space"):
        return None
    return {"plant_seed": 11 + row["plant"], "payload_mass": 0.0}


def read(tmp_path, text):
    path = tmp_path / "results.csv"
    path.write_text(text)
    warnings = []
    latest = usable_rows(ResultsTable(path, COLUMNS).read(warnings.append), expected, LOST, warnings.append)
    return latest, warnings


def test_good_rows_read_back_as_written(tmp_path):
    latest, warnings = read(tmp_path, HEADER + GOOD + "nominal,1,pd_plus,space,failed,boom,12,0.0,\n")
    assert warnings == []
    assert latest[("nominal", 0, "pd_plus", "ground")]["worst_error"] == 0.5
    assert math.isnan(latest[("nominal", 1, "pd_plus", "space")]["worst_error"])
    assert "_line" not in latest[("nominal", 0, "pd_plus", "ground")]


@pytest.mark.parametrize(
    "line, why",
    [
        ("nominal,0,pd_plus,ground,ok,,11,0.0,nan\n", "an ok run with worst_error = nan"),
        ("nominal,0,pd_plus,ground,ok,,11,0.0,inf\n", "an ok run with worst_error = inf"),
        ("nominal,0,pd_plus,ground,ok,,11,0.0,\n", "an ok run with worst_error = nan"),
        ("bogus,0,pd_plus,ground,ok,,11,0.0,0.5\n", "no run 'bogus' plant 0"),
        ("nominal,0,computed_torque,ground,ok,,11,0.0,0.5\n", "no run 'nominal' plant 0 'computed_torque'"),
        ("nominal,-3,pd_plus,ground,ok,,8,0.0,0.5\n", "plant -3 is not a plant index"),
        ("nominal,,pd_plus,ground,ok,,11,0.0,0.5\n", "plant nan is not a plant index"),
        ("nominal,0,pd_plus,ground,great,,11,0.0,0.5\n", "status 'great' is neither ok nor failed"),
        ("nominal,0,pd_plus,ground,ok,,11,5.0,0.5\n", "payload_mass 5.0 is not plant 0's draw (0.0)"),
        ("nominal,7,pd_plus,ground,ok,,11,0.0,0.5\n", "plant_seed 11 is not plant 7's draw (18)"),
    ],
)
def test_a_row_that_cannot_be_the_campaigns_is_ignored_by_name(tmp_path, line, why):
    latest, warnings = read(tmp_path, HEADER + line)
    assert latest == {}
    assert len(warnings) == 1 and "1 rows ignored" in warnings[0] and f"line 2: {why}" in warnings[0]


def test_a_repeated_run_is_named_and_its_last_row_counts(tmp_path):
    lost = f"nominal,0,pd_plus,ground,failed,{LOST} (X: y),11,0.0,\n"
    latest, warnings = read(tmp_path, HEADER + lost + GOOD)
    assert warnings == [] and latest[("nominal", 0, "pd_plus", "ground")]["status"] == "ok"
    latest, warnings = read(tmp_path, HEADER + GOOD + GOOD.replace("0.5\n", "0.25\n"))
    assert latest[("nominal", 0, "pd_plus", "ground")]["worst_error"] == 0.25
    assert warnings == ["results.csv: 1 rows repeat a finished run (line 3); the last row of each run counts"]


@pytest.mark.parametrize(
    "text, words",
    [
        (HEADER + "nominal,0,pd_plus,ground,ok,,11,0.0,abc\n", "line 2, column 'worst_error': expected a number, got 'abc'"),
        (HEADER + "nominal,x,pd_plus,ground,ok,,11,0.0,0.5\n", "line 2, column 'plant': expected an integer, got 'x'"),
        (HEADER + "nominal,0,pd_plus\n", "line 2 has 3 fields, expected 9"),
        (HEADER.replace("worst_error", "best_error") + GOOD, "its columns are not this campaign's"),
        (HEADER + '"never closed\n', "line 2 has 1 fields"),
    ],
)
def test_a_damaged_table_is_one_typed_error_naming_where(tmp_path, text, words):
    with pytest.raises(ValueError, match=None) as e:
        read(tmp_path, text)
    assert words in str(e.value) and "\n" not in str(e.value)


def test_a_table_that_is_not_utf8_is_refused(tmp_path):
    (tmp_path / "results.csv").write_bytes(HEADER.encode() + b"\xff\xfe\x00\n")
    with pytest.raises(ValueError, match="is not UTF-8 text"):
        ResultsTable(tmp_path / "results.csv", COLUMNS).read(lambda _: None)


def test_a_last_row_cut_short_is_removed_with_a_warning(tmp_path):
    # Longer than one read-back block, so the cut is found across blocks.
    text = HEADER + GOOD + "nominal,1,pd_plus,ground,ok,," + "9" * 70000
    latest, warnings = read(tmp_path, text)
    assert list(latest) == [("nominal", 0, "pd_plus", "ground")]
    assert any("cut short" in w for w in warnings)
    assert (tmp_path / "results.csv").read_text() == HEADER + GOOD


def test_a_link_in_place_of_the_table_is_neither_read_nor_written_through(tmp_path):
    outside = tmp_path / "outside.csv"
    outside.write_text(HEADER + GOOD)
    folder = tmp_path / "campaign"
    folder.mkdir()
    os.symlink(outside, folder / "results.csv")
    table = ResultsTable(folder / "results.csv", COLUMNS)
    with pytest.raises(ValueError, match="is a symbolic link"):
        table.read(lambda _: None)
    with pytest.raises(OSError):
        table.append({c: "x" for c in COLUMNS})
    assert outside.read_text() == HEADER + GOOD


def test_a_fifo_in_place_of_the_table_is_refused_without_waiting(tmp_path):
    os.mkfifo(tmp_path / "results.csv")
    with pytest.raises(ValueError, match="is not a regular file"):
        ResultsTable(tmp_path / "results.csv", COLUMNS).read(lambda _: None)


@pytest.mark.parametrize(
    "state, words",
    [
        ("[]", "is not the state this campaign wrote (it lacks options, basis, tuning, identification)"),
        ('{"options": 5, "basis": {}, "tuning": {}, "identification": {}}', "it lacks options"),
        ('{"options": {"dura', "cannot be read (Unterminated string"),
        ("[" * 100000, "cannot be read (maximum recursion depth"),
        ('{"options": {}, "basis": {}, "tuning": {}, "identification": {}}', "no option 'duration'"),
        (None, "it is not a regular file; a link is not followed"),
    ],
)
def test_a_damaged_campaign_state_is_one_line_on_resume(tmp_path, capsys, state, words):
    from zerog.campaign import main
    from zerog.campaign.folder import MARKER, STATE

    folder = tmp_path / "campaign"
    folder.mkdir()
    (folder / MARKER).write_text('{"kind": "zerog campaign", "version": 1}')
    if state is None:
        os.mkfifo(folder / STATE)  # read as it is, a FIFO would block the campaign
    else:
        (folder / STATE).write_text(state)
    before = sorted(p.name for p in folder.iterdir())
    assert main(["--resume", "--out", str(folder), "--no-progress", "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1
    assert sorted(p.name for p in folder.iterdir()) == before


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda f, outside: os.symlink(outside, f / "report.md"), "report.md' is a symbolic link"),
        (lambda f, outside: os.symlink(outside.parent, f / "records"), "records' is a symbolic link"),
        (lambda f, outside: ((f / "figures").mkdir(), os.symlink(outside, f / "figures" / "box_ground.png")), "box_ground.png' is a symbolic link"),
        (lambda f, outside: os.mkfifo(f / "summary.json"), "summary.json' is not a regular file"),
        (lambda f, outside: (f / "identification").write_text("x"), "identification' is not a folder"),
    ],
)
def test_resume_never_writes_through_a_link_put_into_the_campaign(tmp_path, capsys, make, words):
    from zerog.campaign import main
    from zerog.campaign.folder import MARKER

    outside = tmp_path / "thesis.tex"
    outside.write_text("keep me")
    folder = tmp_path / "campaign"
    folder.mkdir()
    (folder / MARKER).write_text('{"kind": "zerog campaign", "version": 1}')
    make(folder, outside)
    assert main(["--resume", "--out", str(folder), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert words in err and "move it out of the campaign folder" in err and err.count("\n") == 1
    assert outside.read_text() == "keep me"


def test_a_bench_report_folder_is_refused_without_offering_overwrite(tmp_path, capsys):
    from zerog.bench.report_folder import MARKER as BENCH_MARKER
    from zerog.campaign import main

    report = tmp_path / "report"
    report.mkdir()
    (report / "report.md").write_text("a bench report")
    (report / BENCH_MARKER).write_text('{"kind": "zerog bench report", "files": ["report.md"]}')
    assert main(["--out", str(report), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "holds a zerog bench report: a campaign goes into a new or empty folder" in err and "--overwrite" not in err
    assert sorted(p.name for p in report.iterdir()) == sorted([BENCH_MARKER, "report.md"])


def test_an_interrupted_campaign_says_what_it_kept(tmp_path, monkeypatch, capsys):
    import zerog.campaign as command
    from zerog.campaign.folder import MARKER

    def interrupted(options, progress):
        raise KeyboardInterrupt

    monkeypatch.setattr(command, "run_campaign", interrupted)
    assert command.main(["--out", str(tmp_path / "new"), "--no-progress"]) == 130
    err = capsys.readouterr().err
    assert "nothing was kept" in err and "--resume" not in err and err.count("\n") == 1
    kept = tmp_path / "kept"
    kept.mkdir()
    (kept / MARKER).write_text('{"kind": "zerog campaign", "version": 1}')
    assert command.main(["--resume", "--out", str(kept), "--no-progress"]) == 130
    assert "every finished run is in" in capsys.readouterr().err


def test_a_ray_cluster_that_cannot_be_joined_is_one_typed_error(monkeypatch):
    ray = pytest.importorskip("ray")
    from zerog.campaign.executor import OnRay
    from zerog.campaign.options import CampaignError

    def refused(**kwargs):
        raise ConnectionError("Could not find any running Ray instance.\nPlease start one")

    monkeypatch.setattr(ray, "is_initialized", lambda: False)
    monkeypatch.setattr(ray, "init", refused)
    with pytest.raises(CampaignError, match=r"cannot join the Ray cluster at 'head:6379' \(ConnectionError: Could not find any running Ray instance.\)"):
        OnRay(address="head:6379")


def test_a_cluster_that_cannot_be_joined_is_found_before_the_identification(tmp_path, monkeypatch):
    ray = pytest.importorskip("ray")
    from zerog.campaign import campaign as campaign_module
    from zerog.campaign.options import CampaignError, CampaignOptions

    def refused(**kwargs):
        raise ConnectionError("Could not find any running Ray instance.")

    def identified(*args, **kwargs):
        raise AssertionError("the arm was identified before the cluster answered")

    monkeypatch.setattr(ray, "is_initialized", lambda: False)
    monkeypatch.setattr(ray, "init", refused)
    monkeypatch.setattr(campaign_module, "identify_arm", identified)
    out = tmp_path / "campaign"
    options = CampaignOptions(out=out, address="head:6379", plants=1, scenarios=("nominal",), duration=1.0)
    with pytest.raises(CampaignError, match=r"cannot join the Ray cluster at 'head:6379'"):
        campaign_module.run_campaign(options, progress=lambda _: None)
    assert not out.exists(), "the folder this call made is removed when nothing was kept"
