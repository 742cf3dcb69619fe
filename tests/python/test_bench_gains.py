"""The bench's gain design and gains files: the formulas of zerog.bench.gains, what a file
section replaces and keeps, and the refusals, without running a bench."""

import numpy as np
import pytest

from zerog.bench.gains import DesignRule, GainsError, design_gains, read_gains_file, switching_gain

INERTIA = np.array([2000.0, 3000.0, 600.0, 15.0, 13.0, 3.0])


def test_the_designed_gains_are_the_documented_formulas():
    rule = DesignRule(bandwidth=20.0, damping=0.8, boundary_layer=0.1)
    g = design_gains(INERTIA, np.full(6, 7.0), rule)
    np.testing.assert_allclose(g["pd_plus"]["kp"], INERTIA * 400.0)
    np.testing.assert_allclose(g["pd_plus"]["kd"], 2 * 0.8 * 20.0 * INERTIA)
    np.testing.assert_allclose(g["variable_structure"]["upsilon"], 7.0)
    np.testing.assert_allclose(g["variable_structure"]["boundary_layer"], 0.1)
    cascade = g["cascaded_pd_plus"]
    # Same stiffness K_P* K_p and damping K_P* as PD+.
    np.testing.assert_allclose(cascade["velocity_kp"] * cascade["position_kp"], g["pd_plus"]["kp"])
    np.testing.assert_allclose(cascade["velocity_kp"], g["pd_plus"]["kd"])
    np.testing.assert_allclose(g["computed_torque"]["kp"], 400.0)
    np.testing.assert_allclose(g["computed_torque"]["kd"], 32.0)


def test_a_file_section_replaces_its_gains_and_keeps_the_optional_ones(tmp_path):
    path = tmp_path / "g.toml"
    path.write_text("[design]\nboundary_layer = 0.2\n[variable_structure]\nkp = 1.0\nkd = [1, 2, 3, 4, 5, 6]\nupsilon = 3.0\n")
    rule, explicit = read_gains_file(path, 6)
    g = design_gains(INERTIA, np.zeros(6), rule, explicit)
    np.testing.assert_array_equal(g["variable_structure"]["kp"], 1.0)
    np.testing.assert_array_equal(g["variable_structure"]["kd"], [1, 2, 3, 4, 5, 6])
    # Not in the section: the designed boundary layer (with the file's rule), not the pure sign.
    np.testing.assert_array_equal(g["variable_structure"]["boundary_layer"], 0.2)
    np.testing.assert_allclose(g["pd_plus"]["kp"], INERTIA * 900.0)  # designed


@pytest.mark.parametrize(
    "text, words",
    [
        ("[pd_plus]\nkp = true\nkd = 1.0\n", "expected a number or 6 numbers"),
        ("[pd_plus]\nkp = [1, 2]\nkd = 1.0\n", "one per joint"),
        ("[pd_plus]\nkp = nan\nkd = 1.0\n", "finite gains >= 0"),
        ("[design]\ndamping = 0\n", "damping must be a finite number > 0"),
        ("[cascaded_pd_plus]\nposition_kp = 1\nposition_kd = 0\nvelocity_kp = 1\nvelocity_kd = 0\nvelocity_feedforward = 'on'\n", "velocity_feedforward"),
        ("not toml [", "not valid TOML"),
    ],
)
def test_bad_gains_files_name_the_key(tmp_path, text, words):
    path = tmp_path / "g.toml"
    path.write_text(text)
    with pytest.raises(GainsError) as info:
        read_gains_file(path, 6)
    assert words in str(info.value) and "g.toml" in str(info.value)


def test_the_switching_gain_is_the_held_out_error_percentile():
    errors = [np.linspace(-1, 1, 1001) * (j + 1) for j in range(5)] + [np.array([])]
    upsilon = switching_gain(errors, 1.2)
    np.testing.assert_allclose(upsilon[:5], 1.2 * 0.99 * np.arange(1, 6), rtol=1e-12)
    assert upsilon[5] == 0.0  # a joint without held-out equations
