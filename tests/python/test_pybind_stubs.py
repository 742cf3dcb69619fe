"""The hand-written stubs say what the compiled module does: mypy's stubtest compares every
name and signature of python/zerog/_native.pyi with the installed extension, and mypy
type-checks the pure-Python package against them (py.typed ships with it)."""

import subprocess
import sys
from pathlib import Path

import zerog

PACKAGE = Path(zerog.__file__).parent


def test_stubs_match_the_extension():
    run = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "zerog._native"], capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stdout + run.stderr


USER_CODE = """
import numpy as np
import zerog

model: zerog.Model = zerog.Model.default_robot()
q = np.zeros(model.dof)
tau: np.ndarray = model.rnea(q, q, q)
M = model.mass_matrix(np.zeros((10, model.dof)))
c = zerog.PdPlus(model, zerog.Hold(q), 100.0, 10.0, mode="space")
u = c.step(0.0, q, q)
feedback: np.ndarray = c.last_parts["feedback"]
with zerog.RecordWriter("run.mcap", zerog.RunMetadata.for_model(model)) as w:
    w.write_command(0.0, u, **c.last_parts)  # the parts' keys are write_command's keywords
record: zerog.Record = zerog.read_record("run.mcap")
"""


def test_the_package_type_checks_and_is_marked_typed(tmp_path):
    assert (PACKAGE / "py.typed").is_file() and (PACKAGE / "_native.pyi").is_file()
    source = Path(__file__).resolve().parents[2] / "python" / "zerog"
    user = tmp_path / "user.py"
    user.write_text(USER_CODE)
    for target in (str(source), str(user)):
        run = subprocess.run(
            [sys.executable, "-m", "mypy", "--strict", "--no-incremental", target],
            capture_output=True,
            text=True,
            timeout=600,
            cwd=tmp_path,
        )
        assert run.returncode == 0, target + "\n" + run.stdout + run.stderr
    # A wrong call is caught by the stubs: the test can fail.
    user.write_text(USER_CODE + "model.rnea(q, q)\n")
    run = subprocess.run(
        [sys.executable, "-m", "mypy", "--no-incremental", str(user)], capture_output=True, text=True, cwd=tmp_path
    )
    assert run.returncode != 0 and "rnea" in run.stdout
