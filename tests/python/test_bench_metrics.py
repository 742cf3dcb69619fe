"""The tracking metrics of a record: each number against its definition on a small record
made by hand (two joints, values whose maxima, RMS and counts are known exactly), a NaN
sample, and the faults counted."""

import math

import numpy as np
import pytest

from zerog.bench.metrics import MOVING, tracking_metrics
from zerog.records import CommandLog, JointStateLog, Record, ReferenceLog, RunMetadata, StatusLog


def record(q_desired, q, qd_desired, tau, saturated, faults):
    n = len(q)
    ns = np.arange(n, dtype=np.int64) * 1_000_000
    zeros = np.zeros_like(q)
    return Record(
        metadata=RunMetadata(robot="two", joint_names=["a", "b"]),
        joint_state=JointStateLog(time_ns=ns, q=q, qd=zeros, tau=tau),
        reference=ReferenceLog(time_ns=ns, q=q_desired, qd=qd_desired, qdd=zeros),
        command=CommandLog(
            time_ns=ns, tau=tau, feedforward=zeros, feedback=zeros, switching=zeros,
            saturated=saturated, rate_limited=np.zeros_like(saturated),
        ),
        status=StatusLog(time_ns=ns, fault=faults, step_duration=np.zeros(n), period=np.full(n, 1e-3)),
    )


@pytest.fixture
def hand_made():
    # Joint 1: error 0, -3, 1, 0 (max 3 at sample 1, at rest there); joint 2: 2, 0, 0, -4.
    q_desired = np.array([[1.0, 2.0], [1.0, 0.0], [2.0, 0.0], [0.0, 0.0]])
    q = q_desired - np.array([[0.0, 2.0], [-3.0, 0.0], [1.0, 0.0], [0.0, -4.0]])
    # Joint 1 moves (|qd_d| >= MOVING of its peak) at samples 0 and 2 only; joint 2 always.
    qd_desired = np.array([[1.0, 1.0], [MOVING / 2, 1.0], [-1.0, 1.0], [0.0, 1.0]])
    tau = np.array([[3.0, 0.0], [-4.0, 1.0], [0.0, -1.0], [0.0, 1.0]])
    saturated = np.array([[False, False], [True, False], [True, True], [False, False]])
    faults = [None, {"kind": "TorqueSaturated", "joint": 0, "message": "x"}, None, {"kind": "X", "joint": None, "message": "y"}]
    return record(q_desired, q, qd_desired, tau, saturated, faults)


def test_each_metric_is_its_definition(hand_made):
    m = tracking_metrics(hand_made)
    assert m.max_error.tolist() == [3.0, 4.0]
    assert m.max_error_time.tolist() == pytest.approx([1e-3, 3e-3], abs=1e-15)
    # Joint 1's largest error is at rest; while moving it is 1 (sample 2).
    assert m.moving_max_error.tolist() == [1.0, 4.0]
    assert m.rms_error == pytest.approx([math.sqrt(10 / 4), math.sqrt(20 / 4)], rel=1e-15)
    assert m.rms_torque == pytest.approx([math.sqrt(25 / 4), math.sqrt(3 / 4)], rel=1e-15)
    assert m.max_torque.tolist() == [4.0, 1.0]
    assert m.saturated.tolist() == [2, 1]
    assert m.faulted == 2
    assert m.worst_error == 4.0


def test_a_nan_sample_makes_its_joints_numbers_nan(hand_made):
    hand_made.joint_state.q[2, 1] = np.nan
    m = tracking_metrics(hand_made)
    assert m.max_error[0] == 3.0 and math.isnan(m.max_error[1])
    assert math.isnan(m.rms_error[1]) and math.isnan(m.moving_max_error[1])
    assert m.max_error_time[1] == pytest.approx(2e-3, abs=1e-15)  # where the NaN is


def test_a_record_without_its_channels_is_refused(hand_made):
    hand_made.command = None
    with pytest.raises(ValueError, match="no reference, command or status channel"):
        tracking_metrics(hand_made)
