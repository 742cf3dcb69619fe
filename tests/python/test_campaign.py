"""`zerog campaign` on a small campaign: its rows on a local Ray with two workers equal the
rows of the same campaign run in this process (same seeds), `--resume` runs only the missing
runs and gives the same table, a failing run is a row with its error, the rows of one plant
share its draw (paired), the report and summary have every part, and bad input is refused in
one line before any long work."""

import csv
import json
import shutil

import numpy as np
import pytest

from zerog.campaign import CampaignOptions, main, run_campaign
from zerog.campaign.campaign import RESULTS
from zerog.campaign.folder import MARKER, STATE
from zerog.campaign.runs import TUNING, RunSpec, plant_groups, plant_key, run_one, run_plant
from zerog.campaign.scenarios import FAMILIES

SMALL = dict(
    plants=2,
    scenarios=["nominal", "all"],
    duration=2.0,
    controllers=["pd_plus", "variable_structure"],
    excitation_iterations=3,
    excitation_fundamental=1.0,
    bandwidths=(14.142, 28.284),
    progress_bar=False,
)
#: Columns that differ between two runs of the same campaign: how long each run took.
TIMING = {"wall_seconds"}


def rows_of(folder):
    with open(folder / RESULTS, newline="") as f:
        rows = list(csv.DictReader(f))
    return {(r["scenario"], r["plant"], r["controller"], r["mode"]): {k: v for k, v in r.items() if k not in TIMING} for r in rows}


@pytest.fixture(scope="module")
def inline(tmp_path_factory):
    out = tmp_path_factory.mktemp("campaign") / "inline"
    result = run_campaign(CampaignOptions(out=out, use_ray=False, **SMALL), progress=lambda _: None)
    return out, result


def resumable_copy(source, target):
    """A campaign folder with the source's identification and gains but no runs yet."""
    target.mkdir()
    for name in (MARKER, STATE):
        shutil.copy(source / name, target / name)
    return target


def test_rows_on_ray_with_two_workers_equal_the_sequential_rows(inline, tmp_path):
    ray = pytest.importorskip("ray")
    from zerog.campaign.executor import OnRay

    out, _ = inline
    copy = resumable_copy(out, tmp_path / "ray")
    ray.init(num_cpus=2, include_dashboard=False)
    try:
        pool = OnRay()
        assert pool.workers == 2
        result = run_campaign(CampaignOptions(out=copy, resume=True, figures=False, **SMALL), progress=lambda _: None, pool=pool)
    finally:
        ray.shutdown()
    assert result.ran == 2 * 2 * 2 * 2
    assert rows_of(copy) == rows_of(out)


def test_every_run_is_a_row_and_the_rows_of_a_plant_share_its_draw(inline):
    out, result = inline
    rows = rows_of(out)
    assert len(rows) == 2 * 2 * 2 * 2
    assert all(r["status"] == "ok" for r in rows.values()), [r["error"] for r in rows.values() if r["status"] != "ok"]
    draw_columns = [c for c in next(iter(rows.values())) if "scale" in c or c.startswith(("payload", "plant_seed", "delay", "encoder"))]
    for scenario in SMALL["scenarios"]:
        for plant in ("0", "1"):
            draws = {tuple(r[c] for c in draw_columns) for k, r in rows.items() if k[:2] == (scenario, plant)}
            assert len(draws) == 1  # every controller and mode on the same plant
    # "all" draws every family's perturbation; "nominal" none but the noise.
    nominal = rows[("nominal", "0", "pd_plus", "ground")]
    everything = rows[("all", "0", "pd_plus", "ground")]
    assert float(nominal["payload_mass"]) == 0 and float(nominal["dry_scale_j1"]) == 1 and nominal["delay_steps"] == "1"
    assert float(everything["payload_mass"]) > 0 and float(everything["dry_scale_j1"]) != 1
    assert float(everything["mass_scale_j2"]) != 1 and float(everything["noise_scale"]) > 1
    assert nominal["plant_seed"] != rows[("nominal", "1", "pd_plus", "ground")]["plant_seed"]


def test_resume_runs_only_what_is_missing(inline, tmp_path):
    out, _ = inline
    copy = tmp_path / "resumed"
    shutil.copytree(out, copy)
    lines = (copy / RESULTS).read_text().splitlines(keepends=True)
    # A run whose worker died (its row says so), five whole rows lost and a sixth cut short
    # mid-write, as a killed campaign leaves them.
    header = lines[0].rstrip("\n").split(",")
    cells = next(csv.reader([lines[3]]))
    lost = [c if h in ("scenario", "plant", "controller", "mode") or "scale" in h else "" for h, c in zip(header, cells)]
    lost[header.index("status")], lost[header.index("error")] = "failed", "the run was lost (WorkerCrashedError: gone)"
    lines[3] = ",".join(lost) + "\n"
    (copy / RESULTS).write_text("".join(lines[:-6]) + lines[-6][:40])
    result = run_campaign(CampaignOptions(out=copy, resume=True, use_ray=False, figures=False, **SMALL), progress=lambda _: None)
    assert result.ran == 7
    assert any("cut short" in w for w in result.warnings)
    assert rows_of(copy) == rows_of(out)
    again = run_campaign(CampaignOptions(out=copy, resume=True, use_ray=False, figures=False, **SMALL), progress=lambda _: None)
    assert again.ran == 0
    assert len(again.rows) == 16 and all(r["status"] == "ok" for r in again.rows)


def test_a_failing_run_is_a_row_with_its_error(inline):
    _, result = inline
    bad = {"kp": [1.0] * 6, "kd": [float("nan")] * 6}
    outcome = run_one(result.basis, RunSpec("nominal", 0, "pd_plus", "ground", gains=bad))
    assert outcome.row["status"] == "failed"
    assert outcome.row["error"] and "\n" not in outcome.row["error"]
    assert outcome.row["scenario"] == "nominal" and outcome.row["plant_seed"]


def without_timing(row):
    return {k: v for k, v in row.items() if k not in TIMING}


def test_runs_on_one_compiled_plant_give_the_rows_of_runs_each_on_their_own_plant(inline):
    _, result = inline
    # On an "all" plant (payload, delay, noise, friction): a run refused by its controller,
    # then runs that each start from the plant the run before left.
    bad = {"kp": [1.0] * 6, "kd": [float("nan")] * 6}
    specs = [RunSpec("all", 1, "pd_plus", "space", gains=bad)] + [RunSpec("all", 1, c, "space") for c in SMALL["controllers"]]
    specs.append(RunSpec("all", 1, "pd_plus", "space"))
    together = run_plant(result.basis, specs)
    assert [r.row["status"] for r in together] == ["failed", "ok", "ok", "ok"]
    for spec, shared in zip(specs, together):
        assert without_timing(shared.row) == without_timing(run_one(result.basis, spec).row)
    with pytest.raises(ValueError, match="every run must be on plant"):
        run_plant(result.basis, [RunSpec("all", 1, "pd_plus", "space"), RunSpec("all", 1, "pd_plus", "ground")])


def test_a_plant_that_cannot_be_built_fails_each_of_its_runs(inline, monkeypatch):
    import zerog.campaign.runs as runs

    _, result = inline

    def broken(*args, **kwargs):
        raise RuntimeError("mj_compile: mass too small")

    monkeypatch.setattr(runs, "Plant", broken)
    specs = [RunSpec("nominal", 0, c, "ground") for c in SMALL["controllers"]]
    rows = [r.row for r in run_plant(result.basis, specs)]
    assert [(r["controller"], r["status"], r["error"]) for r in rows] == [
        (c, "failed", "RuntimeError: mj_compile: mass too small") for c in SMALL["controllers"]
    ]
    assert all(r["plant_seed"] == rows[0]["plant_seed"] and r["wall_seconds"] >= 0 for r in rows)


def test_runs_are_grouped_by_plant_and_mode_in_their_order():
    specs = [RunSpec(s, i, c, m) for s in ("nominal", "all") for i in range(2) for c in ("a", "b", "c") for m in ("ground", "space")]
    groups = plant_groups(specs, 2)
    assert sorted(s.key for g in groups for s in g) == sorted(s.key for s in specs)
    assert all(len(g) <= 2 and len({plant_key(s) for s in g}) == 1 for g in groups)
    # Each plant and mode: its three controllers in two groups, in the order given.
    assert [[s.controller for s in g] for g in groups[:2]] == [["a", "b"], ["c"]]
    assert [plant_key(g[0]) for g in groups[::2]] == [(s, i, m) for s in ("nominal", "all") for i in range(2) for m in ("ground", "space")]
    # The tuning's trials all run on the nominal plant, whatever their index.
    trials = [RunSpec(TUNING, k, "a", "ground") for k in range(5)]
    assert [[s.index for s in g] for g in plant_groups(trials, 2)] == [[0, 1], [2, 3], [4]]
    with pytest.raises(ValueError, match="at least one run per group"):
        plant_groups(specs, 0)


def test_the_report_has_every_part(inline):
    out, result = inline
    text = (out / "report.md").read_text()
    for heading in ["## Verdict", "## Rankings", "## Win rates", "## The paper's claims", "## The paper's premise", "## Gains: the rule", "## Identification"]:
        assert heading in text
    assert text.split("## Verdict\n\n", 1)[1].startswith("Take ")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 16 and set(summary["scenarios"]) == {"nominal", "all"}
    # Where this invocation's time went before its runs, and when their first results came.
    phases = summary["throughput"]["phases"]
    assert set(phases) == {"identification", "tuning", "workers_start", "first_result"}
    assert all(0 <= v < summary["seconds"] for v in phases.values())
    assert "Phases of this invocation: identification " in text
    for scenario in summary["scenarios"].values():
        pair = scenario["modes"]["space"]["pairs"]["pd_plus|variable_structure"]
        assert pair["plants"] == 2 and 0 <= pair["win_rate"] <= 1
        assert pair["verdict"] in ("better", "worse", "not distinguishable")
        assert scenario["premise"]["plants"] == 2
    # Each controller's gains come from its own tuning, chosen among its candidates.
    for c in SMALL["controllers"]:
        assert summary["tuning"]["chosen"][c] in SMALL["bandwidths"]
    for name in ("box_ground.png", "box_space.png", "cdf_ground.png", "cdf_space.png", "win_rates_space.png", "errors_plant0_ground.png"):
        assert (out / "figures" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The figure's traces of this invocation's runs, kept in memory, are those of the records.
    from zerog.campaign.report import error_trace
    from zerog.records import read_record

    assert sorted(result.traces) == sorted((s, c) for s in SMALL["scenarios"] for c in SMALL["controllers"])
    for (s, c), (t, e, j) in result.traces.items():
        t_file, e_file, j_file = error_trace(read_record(out / "records" / f"{s}_{c}_ground.mcap"))
        assert j == j_file and len(t) >= 1000 and np.array_equal(t, t_file) and np.array_equal(e, e_file)
    # The runs the report plots are recorded: plant 0 of each scenario, ground mode.
    assert sorted(p.name for p in (out / "records").iterdir()) == sorted(
        f"{s}_{c}_ground.mcap" for s in SMALL["scenarios"] for c in SMALL["controllers"]
    )


def test_a_new_campaign_into_an_existing_one_is_refused(inline, capsys):
    out, _ = inline
    before = sorted(p.name for p in out.iterdir())
    assert main(["--out", str(out), "--plants", "1"]) == 2
    err = capsys.readouterr().err
    assert "holds a zerog campaign" in err and "--resume" in err and err.count("\n") == 1
    assert sorted(p.name for p in out.iterdir()) == before


@pytest.mark.parametrize(
    "args, words",
    [
        (["--plants", "0"], "plants: expected an integer from 1"),
        (["--scenarios", "payload,bogus"], "scenarios: expected some of"),
        (["--controllers", "pd+,nope"], "controller 'nope'"),
        (["--duration", "nan"], "duration: expected a number"),
        (["--workers", "0"], "workers: expected an integer"),
        (["--resume"], "does not exist: --resume continues a campaign"),
        (["--rated-payload", "-1"], "rated payload"),
        (["--address", "garbage"], "address: expected a Ray cluster address"),
        (["--address", "head:99999"], "address: expected a Ray cluster address"),
        (["--seed", str(2**63)], "seed: expected an integer in [0, 2^63)"),
        (["--urdf", ""], "URDF: expected a path, got an empty one"),
    ],
)
def test_bad_input_is_one_line_before_any_work(tmp_path, capsys, args, words):
    out = tmp_path / "never"
    assert main(["--out", str(out)] + args) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1
    assert not out.exists()


def test_a_folder_with_someone_elses_files_is_refused(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("keep me")
    assert main(["--out", str(out), "--no-progress"]) == 2
    assert "not empty" in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["thesis.tex"]


def test_the_families_are_the_issues():
    assert set(FAMILIES) == {"nominal", "payload", "friction", "armature", "delay", "encoder", "mass", "all"}


def test_the_zerog_command_runs_the_campaign(tmp_path, capsys):
    from zerog import cli

    assert cli.main(["campaign", "--out", str(tmp_path / "c"), "--plants", "-3"]) == 2
    assert "zerog campaign: plants: expected an integer from 1" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:
        cli.main(["campaign", "--help"])
    assert exit_.value.code == 0
    assert "--resume" in capsys.readouterr().out


def test_the_command_resumes_a_campaign_with_its_own_options(inline, tmp_path, capsys):
    out, _ = inline
    copy = tmp_path / "again"
    shutil.copytree(out, copy)
    # Nothing is missing: no run and no Ray; the options left out are the campaign's own.
    assert main(["--resume", "--out", str(copy), "--plants", "2", "--scenarios", "nominal,all", "--no-figures", "--no-progress"]) == 0
    assert "done: 0 runs" in capsys.readouterr().out
    assert rows_of(copy) == rows_of(out)
    assert main(["--resume", "--out", str(copy), "--duration", "3", "--no-progress"]) == 2
    assert "was run with duration = 2.0, not 3.0" in capsys.readouterr().err


def test_an_empty_out_is_one_line(capsys):
    assert main(["--out", ""]) == 2
    err = capsys.readouterr().err
    assert "output folder: expected a path, got an empty one" in err and err.count("\n") == 1


def test_running_out_of_memory_is_one_line(tmp_path, capsys, monkeypatch):
    import zerog.campaign as campaign

    def exhausted(*args, **kwargs):
        raise MemoryError("regressor: cannot allocate 3744000000 bytes")

    monkeypatch.setattr(campaign, "run_campaign", exhausted)
    code = main(["--out", str(tmp_path / "c"), "--plants", "1", "--scenarios", "nominal", "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert err.startswith("zerog campaign: out of memory (regressor: cannot allocate 3744000000 bytes)")
    assert "\n" not in err and "Traceback" not in err
