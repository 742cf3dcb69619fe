"""The `zerog bench` command-line sweep: hostile and careless command lines, each run as its
own process under a 2 GiB address-space cap. A line zerog must refuse ends in one line on
stderr (exit 2) before any long work starts; a valid one (an odd but legal value) starts the
run, which is then interrupted with Ctrl-C (SIGINT) and must end with exit 130 and one line.
In every case: no traceback, no crash, no file of the user's touched, no staging folder left.

Usage: python tools/reliability/cli_sweep.py [--timeout S] [--jobs N]
Prints one line per failing case and a closing line "N passed, N failed".
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Dict, List, Tuple

CAP = 2 * 2**30
NUMBERS = ["nan", "inf", "-inf", "-1", "0", "2", "1e308", "-1e308", "1e-300", "abc", "", "1e6", "99999999999999999999"]
#: The values of NUMBERS each option takes (the rest it must refuse).
VALID = {
    "--duration": {"2"},
    "--payload": {"2"},
    "--excitation-fundamental": {"2"},
    "--excitation-iterations": {"0", "2"},
    "--seed": {"0", "2"},
}
#: Before every case's own options (a later option wins): a valid run reaches its first
#: Python step, where Ctrl-C is seen, in seconds.
BASE = ["--excitation-iterations", "3"]
#: Input files that are valid (an empty TOML gains file is "no sections": all designed).
VALID_FILES = {("--gains", "empty")}


def _child() -> None:
    """In the child before it starts: the memory cap, and Ctrl-C as a terminal gives it (a
    sweep started in the background inherits SIGINT ignored, and Python keeps it so)."""
    resource.setrlimit(resource.RLIMIT_AS, (CAP, CAP))
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _files(tmp: Path) -> Dict[str, Path]:
    """Hostile input files: paths that are not regular files, files that are not what they say."""
    f: Dict[str, Path] = {}
    f["folder"] = tmp
    f["missing"] = tmp / "missing"
    f["fifo"] = tmp / "fifo"
    os.mkfifo(f["fifo"])
    f["dev_zero"] = Path("/dev/zero")
    f["dev_null"] = Path("/dev/null")
    f["etc_passwd"] = Path("/etc/passwd")
    f["loop"] = tmp / "loop"
    os.symlink(tmp / "loop", f["loop"])
    f["huge"] = tmp / "huge.urdf"
    with open(f["huge"], "wb") as h:
        h.truncate(3 * 2**30)
    f["binary"] = tmp / "binary.json"
    f["binary"].write_bytes(bytes(range(256)) * 4)
    f["empty"] = tmp / "empty.toml"
    f["empty"].write_text("")
    f["deep_json"] = tmp / "deep.json"
    f["deep_json"].write_text("[" * 100_000 + "]" * 100_000)
    f["deep_toml"] = tmp / "deep.toml"
    f["deep_toml"].write_text("a = " + "[" * 10_000 + "]" * 10_000)
    f["deep_xml"] = tmp / "deep.urdf"
    f["deep_xml"].write_text("<robot name='r'>" + "<a>" * 100_000 + "</a>" * 100_000 + "</robot>")
    chain = "".join(f"<link name='l{i}'><inertial><mass value='1'/><inertia ixx='1' iyy='1' izz='1' ixy='0' ixz='0' iyz='0'/></inertial></link>" for i in range(5001))
    chain += "".join(f"<joint name='j{i}' type='revolute'><parent link='l{i}'/><child link='l{i + 1}'/><axis xyz='0 0 1'/><limit effort='1' velocity='1' lower='-1' upper='1'/></joint>" for i in range(5000))
    f["long_chain"] = tmp / "chain.urdf"
    f["long_chain"].write_text(f"<robot name='r'>{chain}</robot>")
    for name, body in {
        "gains_huge": '{"pd_plus": {"kp": 1e308, "kd": 1}}',
        "gains_text": '{"pd_plus": {"kp": "100", "kd": 1}}',
        "gains_nan": '{"pd_plus": {"kp": NaN, "kd": 1}}',
        "gains_bool": '{"pd_plus": {"kp": true, "kd": 1}}',
        "gains_list": '{"pd_plus": {"kp": [1, 2], "kd": 1}}',
        "gains_nested": '{"pd_plus": {"kp": [[1]], "kd": 1}}',
        "gains_bigint": '{"pd_plus": {"kp": 1' + "0" * 400 + ', "kd": 1}}',
        "gains_section": '{"pd_plus": 3}',
        "gains_top": "[1, 2]",
        "gains_design": '{"design": {"bandwidth": 1e9}}',
        "gains_filter": '{"cascaded_pd_plus": {"position_kp": 1, "position_kd": 1, "velocity_kp": 1, "velocity_kd": 1, "derivative_filter_time": 1e9}}',
        "gains_longkey": '{"pd_plus": {"' + "k" * 100_000 + '": 1}}',
    }.items():
        f[name] = tmp / f"{name}.json"
        f[name].write_text(body)
    return f


def _outs(tmp: Path) -> Dict[str, Path]:
    """--out folders a run must refuse without touching them."""
    o: Dict[str, Path] = {}
    o["file"] = tmp / "out_file"
    o["file"].write_text("the user's")
    o["under_file"] = o["file"] / "report"
    o["users_folder"] = tmp / "users"
    (o["users_folder"] / "records").mkdir(parents=True)
    (o["users_folder"] / "records" / "flight.mcap").write_bytes(b"the user's")
    o["link"] = tmp / "out_link"
    os.symlink(o["users_folder"], o["link"])
    o["report_no_overwrite"] = tmp / "report"
    o["report_no_overwrite"].mkdir()
    (o["report_no_overwrite"] / "report.md").write_text("old")
    (o["report_no_overwrite"] / ".zerog-bench-report.json").write_text(json.dumps({"kind": "zerog bench report", "files": ["report.md"]}))
    o["report_with_foreign"] = tmp / "report2"
    o["report_with_foreign"].mkdir()
    (o["report_with_foreign"] / "mine.txt").write_text("the user's")
    (o["report_with_foreign"] / ".zerog-bench-report.json").write_text(json.dumps({"kind": "zerog bench report", "files": []}))
    o["proc"] = Path("/proc/zerog-report")
    return o


Case = Tuple[str, List[str], bool]  # name, argv, valid


def cases(tmp: Path) -> List[Case]:
    files, outs = _files(tmp), _outs(tmp)
    good_out = ["--out", str(tmp / "fresh")]
    c: List[Case] = []
    for option, value in itertools.product(VALID, NUMBERS):
        c.append((f"{option} {value!r}", [option, value] + good_out, value in VALID[option]))
    for name, path in files.items():
        for option in ("--urdf", "--gains"):
            if name.startswith("gains_") and option == "--urdf":
                continue
            c.append((f"{option} {name}", [option, str(path)] + good_out, (option, name) in VALID_FILES))
    for name, path in outs.items():
        c.append((f"--out {name}", ["--out", str(path)], False))
        if name != "report_no_overwrite":  # with --overwrite that one is a valid run
            c.append((f"--out {name} --overwrite", ["--out", str(path), "--overwrite"], False))
    for value in ["", ",", "pid", "pd+,pd", "vs," * 10, "x" * 10_000, "pd+;rm -rf /"]:
        c.append((f"--controllers {value[:20]!r}", ["--controllers", value] + good_out, False))
    for option in ("--base", "--tip"):
        for value in ["", "nowhere", "x" * 10_000, "../../etc"]:
            c.append((f"{option} {value[:20]!r}", [option, value] + good_out, False))
    c.append(("--mode moon", ["--mode", "moon"] + good_out, False))
    c.append(("unknown option", ["--frobnicate"] + good_out, False))
    return c


def _snapshot(tmp: Path) -> Dict[str, bytes]:
    snap = {}
    for root, _, names in os.walk(tmp):
        for n in names:
            p = Path(root) / n
            if p.is_file() and not p.is_symlink() and p.stat().st_size < 2**20:
                snap[str(p)] = p.read_bytes()
    return snap


def run_case(zerog: List[str], argv: List[str], valid: bool, timeout: float) -> Tuple[bool, str]:
    """Runs one command line; (it behaved, its stderr line or what went wrong)."""
    p = subprocess.Popen(zerog + BASE + argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, errors="replace", preexec_fn=_child)
    assert p.stdout is not None
    started = False
    for line in p.stdout:  # the run's progress, until it ends or starts its long work
        if line.startswith("[1/5]"):
            started = True
            p.send_signal(signal.SIGINT)
            break
    try:
        _, stderr = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        return False, f"no answer within {timeout} s" + (" of Ctrl-C" if started else "")
    lines = [l for l in stderr.strip().splitlines() if l.strip()]
    if p.returncode < 0:
        return False, f"killed by signal {signal.Signals(-p.returncode).name}"
    if "Traceback" in stderr:
        return False, "traceback: " + lines[-1][:200]
    if started != valid:
        return False, "long work started" if started else f"a valid input refused: {stderr[-300:]!r}"
    if valid:
        # The run's progress may precede it (the excitation design's iterations).
        if p.returncode != 130 or not lines or not lines[-1].startswith("zerog bench: interrupted"):
            return False, f"exit {p.returncode} (expected 130 and one line): {stderr[-300:]!r}"
        lines = lines[-1:]
    elif p.returncode != 2 or len(lines) != 1:
        return False, f"exit {p.returncode} (expected 2), {len(lines)} stderr lines: {stderr[-300:]!r}"
    if "root:x:0:0" in stderr:
        return False, "the error quotes a file's content"
    if len(lines[0]) > 2000:
        return False, f"an error line of {len(lines[0])} characters"
    return True, lines[0]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--timeout", type=float, default=60.0)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--verbose", action="store_true", help="print every case's error line")
    args = p.parse_args()
    zerog = [sys.executable, "-m", "zerog.bench"]
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        all_cases = cases(tmp)
        before = _snapshot(tmp)
        with ThreadPoolExecutor(args.jobs) as pool:
            results = list(pool.map(lambda c: run_case(zerog, c[1], c[2], args.timeout), all_cases))
        after = _snapshot(tmp)
        # The two checks of the whole sweep: the user's files, and no staging folder left.
        changed = sorted(k for k in before if after.get(k) != before[k])
        left = [n for n in os.listdir(tmp) if ".zerog-" in n]
    checks = [(name, ok, line) for (name, _, _), (ok, line) in zip(all_cases, results)]
    checks.append(("the user's files", not changed, f"changed or deleted: {changed}"))
    checks.append(("staging folders", not left, f"left behind: {left}"))
    for name, ok, line in checks:
        if not ok or args.verbose:
            print(f"{'ok  ' if ok else 'FAIL'} {name}: {line}")
    valid = sum(1 for c in all_cases if c[2])
    failed = sum(1 for _, ok, _ in checks if not ok)
    print(f"{len(all_cases)} command lines: {len(all_cases) - valid} to refuse, {valid} valid (interrupted)")
    print(f"{len(checks) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
