"""`zerog bench` end to end on a short trajectory: the report has every table and figure, the
numbers of its tables are those recomputed from the MCAP records (read with the `mcap`
package, not zerog's reader), the same seed gives the same numbers, the paper's claims are
reported either way, and bad input is refused in one line before any long work."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from zerog.bench import main

SHORT = ["--duration", "3", "--excitation-iterations", "3", "--excitation-fundamental", "1.0"]
TABLES = [
    "max |e| [rad]",
    "time of max |e| [s]",
    "max |e| while moving (desired speed >= 5 % of its peak) [rad]",
    "RMS e [rad]",
    "RMS torque [N m]",
    "max |torque| [N m]",
    "saturated samples [count]",
]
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
        np.testing.assert_allclose(
            tables["time of max |e| [s]"][(controller, mode)], t_ref[np.abs(e).argmax(axis=0)] * 1e-9, rtol=5e-4
        )
        speed = np.abs(reference["qd"])
        moving = np.where(speed >= 0.05 * speed.max(axis=0), np.abs(e), 0.0).max(axis=0)
        np.testing.assert_allclose(
            tables["max |e| while moving (desired speed >= 5 % of its peak) [rad]"][(controller, mode)], moving, rtol=5e-4
        )
        saturated = np.asarray(command["saturated"], bool).sum(axis=0)
        np.testing.assert_array_equal(tables["saturated samples [count]"][(controller, mode)], saturated)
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


def test_the_paper_claims_follow_from_the_runs(report):
    summary = json.loads((report / "summary.json").read_text())
    runs = {(r["controller"], r["mode"]): r for r in summary["runs"]}
    worst = {c: max(runs[(c, "ground")]["max_error"]) for c in TITLES.values()}
    claims = {c["claim"]: c["holds"] for c in summary["claims"]}
    assert claims["cascaded PD+ keeps every joint within ±8e-3 rad"] == (worst["cascaded_pd_plus"] <= 8e-3)
    assert claims["VS keeps every joint within ±2e-2 rad"] == (worst["variable_structure"] <= 2e-2)
    assert claims["PD+ keeps every joint within ±2e-2 rad"] == (worst["pd_plus"] <= 2e-2)

    def compared(a, b):  # as the report decides: within 5 % is not resolved
        return None if abs(b - a) < 0.05 * abs(b) else a < b

    vs, pd = runs[("variable_structure", "ground")]["rms_error"][2], runs[("pd_plus", "ground")]["rms_error"][2]
    assert claims["VS tracks joint 3 better than PD+ (RMS error)"] == compared(vs, pd)
    single = min(worst["variable_structure"], worst["pd_plus"])
    assert claims["cascaded PD+ tracks better than the single-loop VS and PD+"] == compared(
        worst["cascaded_pd_plus"], single
    )
    text = (report / "report.md").read_text()
    for claim in summary["claims"]:
        assert claim["claim"] in text and "rad" in claim["evidence"]
    if any(c["holds"] is False for c in summary["claims"]):
        assert "A claim that does not hold is reported as measured" in text


def test_the_verdict_names_the_best_controller_in_space(report):
    summary = json.loads((report / "summary.json").read_text())
    space = {r["controller"]: max(r["max_error"]) for r in summary["runs"] if r["mode"] == "space"}
    best = min(space, key=space.get)
    title = {v: k for k, v in TITLES.items()}[best]
    assert summary["verdict"].startswith(f"Take {title}:")
    assert summary["ranking"]["space"][0][0] == best
    # Tiers: each controller within 5 % of its tier's best, each tier's best more than 5 %
    # behind the previous tier's.
    tiers = summary["ranking"]["space"]
    for tier in tiers:
        assert all(space[c] <= 1.05 * space[tier[0]] for c in tier)
    for previous, tier in zip(tiers, tiers[1:]):
        assert space[tier[0]] > 1.05 * space[previous[0]]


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
    # ... and another seed other numbers (the noise, the trajectories and the plant's start).
    other = tmp_path / "other"
    assert main(SHORT + ["--out", str(other), "--seed", "8", "--no-figures", "--controllers", "pd+", "--mode", "ground"]) == 0
    third = json.loads((other / "summary.json").read_text())
    assert third["runs"][0]["max_error"] != next(r for r in first["runs"] if r["controller"] == "pd_plus")["max_error"]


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


def write_bytes(path, data):
    path.write_bytes(data)
    return path


def fifo(path):
    os.mkfifo(path)
    return path


def sparse(path, size):
    """A file of ``size`` bytes that takes no disk (a hole)."""
    with open(path, "wb") as f:
        f.truncate(size)
    return path


def user_folder(path):
    """A folder of a user's own files, as a --out that must not be touched."""
    (path / "records").mkdir(parents=True)
    (path / "records" / "flight.mcap").write_bytes(b"the user's")
    return path


def _massless_tip():
    """The default robot with link_6's <inertial> removed: zerog loads it (a massless body is
    a valid URDF), MuJoCo refuses a moving body without mass."""
    import xml.etree.ElementTree as ET

    import zerog

    root = ET.fromstring(zerog.DEFAULT_ROBOT_URDF)
    link = next(l for l in root.findall("link") if l.get("name") == "link_6")
    for inertial in link.findall("inertial"):
        link.remove(inertial)
    return ET.tostring(root, encoding="unicode")


MASSLESS_TIP = _massless_tip()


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
        (lambda tmp: ["--controllers", "pd+,pd"], "each at most once"),
        (lambda tmp: ["--seed", "-1"], "seed: expected an integer in [0, 2^63)"),
        (lambda tmp: ["--excitation-fundamental", "50"], "excitation fundamental: expected a number in [0.00174533, 2] rad/s"),
        (lambda tmp: ["--excitation-fundamental", "1e-300"], "excitation fundamental: expected a number in [0.00174533, 2] rad/s"),
        (lambda tmp: ["--mode", "moon"], "argument --mode: invalid choice: 'moon'"),
        (lambda tmp: ["--gains", str(write(tmp / "g.toml", "[design]\nbandwidth = true\n"))], "bandwidth must be a finite number > 0"),
        (lambda tmp: ["--urdf", str(write(tmp / "massless.urdf", MASSLESS_TIP))], "makes no MuJoCo plant"),
        (lambda tmp: ["--urdf", str(write_bytes(tmp / "binary.urdf", b"\xff\xfe<robot"))], "cannot be read as text"),
        (lambda tmp: ["--urdf", str(tmp)], "is a folder"),
        (lambda tmp: ["--urdf", str(fifo(tmp / "urdf.fifo"))], "is a FIFO"),
        (lambda tmp: ["--gains", "/dev/zero"], "is a character device"),
        (lambda tmp: ["--urdf", str(sparse(tmp / "huge.urdf", 3 * 2**30))], "larger than 64 MiB"),
        (lambda tmp: ["--gains", str(sparse(tmp / "huge.json", 2**20 + 1))], "larger than 1 MiB"),
        (lambda tmp: ["--duration", "1e6"], "duration: expected a number in [1, 3600] s"),
        (lambda tmp: ["--duration", "1e9"], "duration: expected a number in [1, 3600] s"),
        (lambda tmp: ["--duration", "nan"], "duration: expected a number in [1, 3600] s"),
        (lambda tmp: ["--payload", "1e300"], "payload: expected a number in [0.001, "),
        (lambda tmp: ["--payload", "-1"], "payload: expected a number in [0.001, "),
        (lambda tmp: ["--payload", "1e-300"], "payload: expected a number in [0.001, "),
        (lambda tmp: ["--excitation-iterations", "1000000000"], "excitation iterations: expected an integer from 0 to 10000"),
        (lambda tmp: ["--gains", str(write(tmp / "g.toml", "[pd_plus]\nkp = 1e308\nkd = 1.0\n"))], "finite gains >= 0 and <= 1e+09"),
        (lambda tmp: ["--gains", str(write(tmp / "g.json", '{"pd_plus": {"kp": "100", "kd": 1}}'))], "expected a number or 6 numbers, got '100'"),
        (lambda tmp: ["--gains", str(write(tmp / "g.toml", "[design]\nbandwidth = 1e5\n"))], "bandwidth must be a finite number > 0.1 and <= 3141.59"),
        (lambda tmp: ["--gains", str(write(tmp / "g.toml", "[design]\nbandwidth = 1e-300\n"))], "bandwidth must be a finite number > 0.1"),
        (lambda tmp: ["--gains", str(write(tmp / "g.json", '{"pd_plus": {"kp": -5, "kp": 5, "kd": 1}}'))], "key 'kp' is given twice"),
        (lambda tmp: ["--urdf", ""], "URDF: expected a path, got an empty one"),
        (lambda tmp: ["--out", "."], "is the current folder or holds it"),
        (lambda tmp: ["--gains", str(write(tmp / "g.json", "[" * 100_000 + "]" * 100_000))], "nested too deeply"),
        (lambda tmp: ["--gains", str(write(tmp / "g.toml", "a = " + "[" * 10_000 + "]" * 10_000))], "nested too deeply"),
        (lambda tmp: ["--out", str(user_folder(tmp / "mine"))], "is not a zerog bench report"),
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
    assert not any(".zerog-" in p.name for p in tmp_path.iterdir())  # no staging folder left
    if (tmp_path / "mine").exists():
        assert (tmp_path / "mine" / "records" / "flight.mcap").read_bytes() == b"the user's"
