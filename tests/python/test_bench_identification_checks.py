"""The bench stops when identification flags its data or a held-out error is beyond its limit
(the controllers would be compared on a model the data do not support), and goes on, with a
warning in the report, for a joint without held-out equations."""

from types import SimpleNamespace

import pytest

from zerog.bench.pipeline import BenchError, _stop_on_doubtful_data


class _Flag:
    """An identification or validation warning as zerog gives it: a code and its words."""

    def __init__(self, code):
        self.code = code

    def __str__(self):
        return f"{self.code}: in words"


def _flagged(identification=(), **validation):
    return (
        SimpleNamespace(warnings=[_Flag(c) for c in identification]),
        {name: SimpleNamespace(warnings=[_Flag(c) for c in codes]) for name, codes in validation.items()},
    )


@pytest.mark.parametrize(
    "identification, validation",
    [
        (["ill_conditioned"], {}),
        (["joint_torque_zero"], {}),
        (["few_samples_per_parameter", "poor_fit"], {}),
        ([], {"consistent": ["validation_error_high"]}),
        ([], {"ols": ["validation_torque_zero"]}),
    ],
)
def test_the_bench_stops_on_doubtful_identification_data(identification, validation):
    ident, checks = _flagged(identification, **validation)
    with pytest.raises(BenchError, match="cannot support a comparison: .*" + (identification + sum(validation.values(), []))[0]):
        _stop_on_doubtful_data(ident, checks)


def test_a_joint_without_held_out_equations_does_not_stop_the_bench():
    ident, checks = _flagged([], consistent=["validation_joint_without_equations"])
    _stop_on_doubtful_data(ident, checks)
