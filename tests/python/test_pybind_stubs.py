"""The stubs say what the compiled module does: mypy's stubtest compares every name and
signature of python/zerog/_native.pyi with the installed extension, mypy type-checks the
pure-Python package against them (py.typed ships with it), and the control laws' classes
there are the text their descriptions give (tools/pybind/write_law_stubs.py writes it)."""

import ast
import importlib.util
import subprocess
import sys
from pathlib import Path

import zerog
from zerog import _native

PACKAGE = Path(zerog.__file__).parent
REPOSITORY = Path(__file__).resolve().parents[2]


def law_stubs_writer():
    path = REPOSITORY / "tools" / "pybind" / "write_law_stubs.py"
    spec = importlib.util.spec_from_file_location("write_law_stubs", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_stubs_match_the_extension():
    run = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "zerog._native"], capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stdout + run.stderr


def test_the_control_laws_stubs_are_what_their_descriptions_give():
    writer = law_stubs_writer()
    _, committed, _ = writer.split((REPOSITORY / "python" / "zerog" / "_native.pyi").read_text())
    assert committed == writer.generated(), "run tools/pybind/write_law_stubs.py (see its docstring)"
    # Every law class of the module is in the generated part, and its docstring is the class's.
    classes = [node for node in ast.parse(committed).body if isinstance(node, ast.ClassDef)]
    laws = {
        name
        for name, value in vars(_native).items()
        if isinstance(value, type) and issubclass(value, _native.Controller) and value is not _native.Controller
    }
    assert {c.name for c in classes} == laws >= {"PdPlus", "VariableStructure", "CascadedPdPlus", "ComputedTorque"}
    for c in classes:
        assert ast.get_docstring(c) == getattr(_native, c.name).__doc__, c.name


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
