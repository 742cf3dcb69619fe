"""Hostile numbers (NaN, ±inf, 1e308, -0.0, huge and empty shapes, wrong dtypes, bad `out=`)
against every Model algorithm and setter, reference and controller: each case ends in a typed
error or a finite result, never an InternalError, a NaN answer or a dead process. The sweep is
tools/reliability/hostile_numbers.py (one test per group here, so `-k controllers` reruns one group); its
cases run in child processes with the address space capped at 2 GiB."""

import importlib.util
import pathlib

import pytest

TOOL = pathlib.Path(__file__).resolve().parents[2] / "tools" / "reliability" / "hostile_numbers.py"
spec = importlib.util.spec_from_file_location("hostile_numbers", TOOL)
hostile = importlib.util.module_from_spec(spec)
spec.loader.exec_module(hostile)


@pytest.mark.parametrize("group", hostile.GROUPS)
def test_hostile_numbers_give_a_typed_error_or_a_finite_result(group):
    counts, failures = hostile.run_group(group)
    assert not failures, "\n".join(failures[:20])
    assert counts["crashed"] == 0
    # The sweep ran: every case was tried and some of each kind of outcome occurred.
    assert counts["tried"] > 50 and counts["typed"] > 0 and counts["finite"] > 0, counts
