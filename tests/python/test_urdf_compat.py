"""URDFs that Pinocchio reads, zerog reads, and the same way.

Real files from example-robot-data, altered as files from other tools are: every joint of the
Panda given a second, different <origin> (ROS's urdfdom, which Pinocchio uses, takes the first),
and negative <dynamics> coefficients (an identification toolbox's unconstrained estimate). zerog
loads them with a warning per element, and its RNEA equals Pinocchio's on the altered file at
random states. Tolerance as in test_pybind_pinocchio.py: relative error 1e-9 (both evaluate
the same recursion in float64; a wrong origin shows as an error of order 1).

Also a file that urdf-rs alone refuses although no dynamics depend on the refused part: the
iCub's <texture/> elements without a file name, inside visuals.
"""

import importlib.util
import re
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import zerog

REPO = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("oracle", REPO / "tools/oracle/make_pinocchio_fixtures.py")
oracle = importlib.util.module_from_spec(_spec)
sys.modules["oracle"] = oracle
_spec.loader.exec_module(oracle)

TOL = 1e-9


def panda_text():
    spec = next(s for s in oracle.ROBOTS if s["robot"] == "panda")
    return spec, (oracle.erd_robots_dir() / spec["path"]).read_text()


def with_second_origins(text):
    """Every joint's <origin> followed by a different one (a garbage pose)."""
    def joint(m):
        body = re.sub(r"(<origin[^>]*/>)", r'\1<origin xyz="0.5 -0.7 0.9" rpy="1.0 0.2 -0.4"/>', m.group(0), count=1)
        return body
    return re.sub(r"<joint\b.*?</joint>", joint, text, flags=re.S)


def test_a_second_origin_is_ignored_as_urdfdom_ignores_it(tmp_path):
    spec, text = panda_text()
    altered = with_second_origins(text)
    joints = len(re.findall(r"<joint\b", text))
    assert altered.count("<origin") > text.count("<origin")
    path = tmp_path / "panda_two_origins.urdf"
    path.write_text(altered)
    model = zerog.Model.from_urdf(path, tip=spec["tip"])
    duplicates = [w for w in model.warnings if "<origin> elements" in w and "the first is used" in w]
    # One warning per joint that had an origin, each naming its joint.
    with_origin = sum(1 for j in re.findall(r"<joint\b.*?</joint>", text, flags=re.S) if "<origin" in j)
    assert len(duplicates) == with_origin and with_origin >= joints - 1
    assert any('joint "panda_joint1"' in w for w in duplicates)

    pin_model, _base, _tip, _locked, names, continuous = oracle.build(spec, path)
    assert model.joint_names == names and not any(continuous)
    data = pin_model.createData()
    model.gravity = pin_model.gravity.linear
    original = zerog.Model.from_urdf(oracle.erd_robots_dir() / spec["path"], tip=spec["tip"])
    np.testing.assert_array_equal(model.parameters, original.parameters)
    rng = np.random.default_rng(13)
    n = model.dof
    for _ in range(20):
        q, qd, qdd = rng.uniform(-2.0, 2.0, (3, n))
        want = pin.rnea(pin_model, data, q, qd, qdd)
        got = model.rnea(q, qd, qdd)
        assert np.linalg.norm(got - want) <= TOL * np.linalg.norm(want)


def test_negative_dynamics_coefficients_are_warnings_not_errors(tmp_path):
    spec, text = panda_text()
    altered, count = re.subn(r'<dynamics[^>]*/>', '<dynamics damping="-0.25" friction="0.5"/>', text)
    if count == 0:
        altered = text.replace("</joint>", '<dynamics damping="-0.25" friction="0.5"/></joint>')
    path = tmp_path / "panda_negative_damping.urdf"
    path.write_text(altered)
    pin.buildModelFromUrdf(str(path))  # Pinocchio reads it
    model = zerog.Model.from_urdf(path, tip=spec["tip"])
    negative = [w for w in model.warnings if '<dynamics damping="-0.25">, negative: not used' in w]
    assert len(negative) == model.dof
    p = model.parameters.reshape(model.dof, 13)
    np.testing.assert_array_equal(p[:, 12], 0.0)  # fv: not used
    np.testing.assert_array_equal(p[:, 11], 0.5)  # fc: used


def test_unused_elements_urdf_rs_refuses_do_not_stop_the_load():
    path = oracle.erd_robots_dir() / "icub_description/robots/icub.urdf"
    if not path.is_file():
        pytest.skip("example-robot-data without the iCub")
    assert "<texture />" in path.read_text()
    pin.buildModelFromUrdf(str(path))
    # The humanoid branches; with a tip it is a chain (the texture no longer matters).
    with pytest.raises(zerog.UrdfError, match="choose a tip link"):
        zerog.Model.from_urdf(path)
    assert zerog.Model.from_urdf(path, tip="r_hand").dof >= 3
