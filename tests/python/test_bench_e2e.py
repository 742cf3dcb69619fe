"""`zerog bench` end to end on a short trajectory: the report has every table and figure, the
numbers of its tables are those recomputed from the MCAP records (read with the `mcap`
package, not zerog's reader), the same seed gives the same numbers, the paper's claims are
reported either way, and bad input is refused in one line before any long work."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from zerog.bench import main

SHORT = ["--duration", "3", "--excitation-iterations", "3", "--excitation-fundamental", "1.0"]
TABLES = ["max |e| [rad]", "RMS e [rad]", "RMS torque [N m]", "max |torque| [N m]", "saturated samples [count]"]
TITLES = {"PD+": "pd_plus", "VS": "variable_structure", "cascaded PD+": "cascaded_pd_plus", "computed torque": "computed_torque"}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "report"
    assert main(SHORT + ["--out", str(out), "--seed", "7"]) == 0
    return out


def channel_arrays(path):
    """topic -> (time_ns, {field: array}) from the MCAP file, by the mcap package."""
    topics = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            topics.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    arrays = {}
    for topic, messages in topics.items():
        fields = {}
        for key in messages[0][1]:
            try:
                fields[key] = np.array([m[key] for _, m in messages], dtype=float)
            except (TypeError, ValueError):
                pass
        arrays[topic] = (np.array([t for t, _ in messages]), fields)
    return arrays


def table(markdown, heading):
    """Rows of the markdown table under `### heading`: (controller, mode) -> numbers."""
    block = markdown.split(f"### {heading}\n", 1)[1].strip().split("\n\n", 1)[0]
    rows = {}
    for line in block.splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[(TITLES[cells[0]], cells[1])] = np.array([float(c) for c in cells[2:]])
    return rows


def test_the_report_has_every_table_and_figure(report):
    text = (report / "report.md").read_text()
    for heading in ["## Verdict", "## The paper's claims", "## Identification", "### Held-out validation", "## Plant and gains", "## Records"]:
        assert heading in text
    for heading in TABLES:
        assert f"### {heading}" in text
        assert len(table(text, heading)) == 8  # 4 controllers x 2 modes
    figures = re.findall(r"!\[[^]]*\]\(figures/([^)]+)\)", text)
    expected = {f"tracking_{c}_ground.png" for c in TITLES.values()}
    expected |= {f"ground_vs_space_{c}.png" for c in TITLES.values()}
    expected |= {"errors_ground.png", "errors_space.png", "zoom_vs_pd_plus.png", "identified_torque.png", "excitation_design.png"}
    assert set(figures) == expected
    for name in figures:
        data = (report / "figures" / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_the_tables_are_what_the_records_say(report):
    text = (report / "report.md").read_text()
    tables = {h: table(text, h) for h in TABLES}
    for (controller, mode), max_error in tables["max |e| [rad]"].items():
        arrays = channel_arrays(report / "records" / f"{controller}_{mode}.mcap")
        t_ref, reference = arrays["/reference"]
        t_js, joint_state = arrays["/joint_state"]
        _, command = arrays["/command"]
        np.testing.assert_array_equal(t_ref, t_js)
        e = reference["q"] - joint_state["q"]
        tau = command["tau"]
        # Four significant digits in the table: a relative rounding error of at most 5e-4.
        np.testing.assert_allclose(max_error, np.abs(e).max(axis=0), rtol=5e-4)
        np.testing.assert_allclose(tables["RMS e [rad]"][(controller, mode)], np.sqrt((e * e).mean(axis=0)), rtol=5e-4)
        np.testing.assert_allclose(tables["RMS torque [N m]"][(controller, mode)], np.sqrt((tau * tau).mean(axis=0)), rtol=5e-4)
        np.testing.assert_allclose(tables["max |torque| [N m]"][(controller, mode)], np.abs(tau).max(axis=0), rtol=5e-4)
        assert len(t_ref) == 3000  # 3 s at 1 kHz


def test_every_record_opens_in_the_mcap_reader(report):
    paths = sorted((report / "records").glob("*.mcap"))
    assert {p.stem for p in paths} == {f"{c}_{m}" for c in TITLES.values() for m in ("ground", "space")} | {"excitation", "validation"}
    for path in paths:
        with open(path, "rb") as f:
            summary = make_reader(f).get_summary()
        topics = {c.topic for c in summary.channels.values()}
        assert {"/metadata", "/joint_state", "/reference", "/command", "/controller_status"} <= topics


def test_the_command_channel_has_the_torque_parts(report):
    for controller in TITLES.values():
        _, command = channel_arrays(report / "records" / f"{controller}_ground.mcap")["/command"]
        parts = command["feedforward"] + command["feedback"] + command["switching"]
        free = ~np.asarray(command["saturated"], bool)
        assert free.any()
        # The parts sum to the torque the law computed (exactly, computed torque within an
        # ulp of its larger terms: 1e-12 relative covers both); saturation only clips that.
        scale = np.abs(command["feedforward"]).max() + np.abs(command["feedback"]).max()
        np.testing.assert_allclose(parts[free], command["tau"][free], rtol=0, atol=1e-12 * scale)
    _, command = channel_arrays(report / "records" / "pd_plus_ground.mcap")["/command"]
    assert np.all(command["switching"] == 0.0) and np.any(command["feedback"] != 0.0)


def test_the_paper_claims_are_reported_with_their_evidence(report):
    summary = json.loads((report / "summary.json").read_text())
    claims = {c["claim"]: c for c in summary["claims"]}
    assert len(claims) == 5
    for claim in claims.values():
        assert isinstance(claim["holds"], bool) and "rad" in claim["evidence"]
    text = (report / "report.md").read_text()
    for claim in claims.values():
        assert claim["claim"] in text
    if not all(c["holds"] for c in claims.values()):
        assert "A claim that does not hold is reported as measured" in text
    assert summary["verdict"].startswith("Take ")
    assert summary["ranking"]["space"][0] in summary["verdict"] or any(
        title in summary["verdict"] for title in TITLES
    )


def test_the_same_seed_gives_the_same_numbers(report, tmp_path):
    again = tmp_path / "again"
    assert main(SHORT + ["--out", str(again), "--seed", "7", "--no-figures"]) == 0
    first = json.loads((report / "summary.json").read_text())
    second = json.loads((again / "summary.json").read_text())
    for s in (first, second):
        s.pop("timings")
        s["options"].pop("figures", None)
        s["excitation"].pop("seconds")
        for r in s["runs"]:
            r.pop("real_time_factor")
            r.pop("median_step_seconds")
    assert first == second


def test_a_gains_file_sets_the_gains_it_names(tmp_path):
    example = Path(__file__).resolve().parents[2] / "examples" / "bench-gains.toml"
    out = tmp_path / "tuned"
    argv = SHORT + ["--gains", str(example), "--controllers", "cascade,pd+", "--mode", "space", "--no-figures"]
    assert main(argv + ["--out", str(out)]) == 0
    gains = json.loads((out / "summary.json").read_text())["gains"]
    assert set(gains) == {"cascaded_pd_plus", "pd_plus"}
    assert gains["cascaded_pd_plus"]["position_kp"] == [40.0] * 6
    assert gains["cascaded_pd_plus"]["velocity_kd"] == [200.0, 300.0, 65.0, 1.5, 1.3, 0.3]
    # PD+ is not in the file: designed with the file's bandwidth, K_P / K_D = ω / (2ζ) = 15.
    kp, kd = np.array(gains["pd_plus"]["kp"]), np.array(gains["pd_plus"]["kd"])
    np.testing.assert_allclose(kp / kd, 15.0, rtol=1e-12)
    record = channel_arrays(out / "records" / "cascaded_pd_plus_space.mcap")
    assert len(record["/command"][0]) == 3000


def write(path, text):
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "args, words",
    [
        (lambda tmp: ["--urdf", str(write(tmp / "bad.urdf", "<robot name='x'><link name='a'/><joint/></robot>"))], "does not load"),
        (lambda tmp: ["--urdf", str(tmp / "missing.urdf")], "does not exist"),
        (lambda tmp: ["--gains", str(write(tmp / "g.toml", "[pd_plus]\nkp = 100.0\n"))], "missing key 'kd'"),
        (lambda tmp: ["--gains", str(write(tmp / "g.json", '{"pd_plus": {"kp": 1, "kd": 1, "ki": 1}}'))], "unknown key 'ki'"),
        (lambda tmp: ["--gains", str(write(tmp / "g.toml", "[computed_torque]\nkp = -1.0\nkd = 1.0\n"))], "finite gains >= 0"),
        (lambda tmp: ["--gains", str(write(tmp / "g.toml", "[lqr]\nq = 1\n"))], "unknown section"),
        (lambda tmp: ["--out", str(write(tmp / "afile", "")) + "/report"], "not writable"),
        (lambda tmp: ["--controllers", "pid"], "controller 'pid'"),
    ],
)
def test_bad_input_is_one_line_before_any_work(args, words, tmp_path):
    out = tmp_path / "out"
    argv = args(tmp_path)
    if "--out" not in argv:
        argv += ["--out", str(out)]
    run = subprocess.run([sys.executable, "-m", "zerog.bench", *argv], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], run.stderr
    assert "[1/5]" not in run.stdout  # nothing long started
    assert not (out / "records").exists() or not any((out / "records").iterdir())
