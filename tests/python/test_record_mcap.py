"""Experiment records from Python: written by zerog, read back into numpy arrays exactly,
opened by the PyPI `mcap` reader (what Foxglove and other tools see), CSV in and out, a file
cut short still read, and the errors a bad file gives."""

import json
import math

import numpy as np
import pytest
from mcap.reader import make_reader

import zerog

DOF = 6


def write_run(path, steps=200, flush_interval=0.01):
    model = zerog.Model.default_robot()
    meta = zerog.RunMetadata.for_model(
        model, controller="pd_plus", mode="ground", gains={"kp": np.full(DOF, 100.0), "bandwidth": 30.0}
    )
    meta.start_time_ns = 1_700_000_000_000_000_000
    rng = np.random.default_rng(5)
    rows = {k: rng.normal(size=(steps, DOF)) for k in ("q", "qd", "tau_m", "q_d", "qd_d", "qdd_d", "tau", "ff", "fb")}
    rows["tau_m"][7] = np.nan  # a sensor dropout survives as NaN
    with zerog.RecordWriter(path, meta, flush_interval=flush_interval) as w:
        for k in range(steps):
            t = k * 1e-3
            w.write_joint_state(t, rows["q"][k], rows["qd"][k], rows["tau_m"][k])
            w.write_reference(t, rows["q_d"][k], rows["qd_d"][k], rows["qdd_d"][k])
            w.write_command(
                t,
                rows["tau"][k],
                feedforward=rows["ff"][k],
                feedback=rows["fb"][k],
                saturated=[k % 2 == 0] + [False] * (DOF - 1),
            )
            fault = {"kind": "NonFiniteVelocity", "joint": 2, "message": "measured velocity is not finite"} if k == steps - 1 else None
            w.write_status(t, fault=fault, step_duration=1.5e-6, period=1e-3)
    return meta, rows


def test_a_record_reads_back_exactly(tmp_path):
    path = tmp_path / "run.mcap"
    meta, rows = write_run(path)
    r = zerog.read_record(path)
    assert not r.truncated
    assert r.metadata.robot == zerog.Model.default_robot().name
    assert r.metadata.urdf_sha256 == zerog.Model.default_robot().urdf_sha256
    assert r.metadata.gains == {"kp": [100.0] * DOF, "bandwidth": [30.0]}
    assert r.metadata.start_time_ns == meta.start_time_ns
    assert r.metadata.zerog_version == zerog.__version__
    np.testing.assert_array_equal(r.joint_state.time_ns, np.arange(200) * 1_000_000)
    np.testing.assert_array_equal(r.joint_state.q, rows["q"])
    np.testing.assert_array_equal(r.joint_state.tau, rows["tau_m"])  # NaN at row 7 too
    np.testing.assert_array_equal(r.reference.qdd, rows["qdd_d"])
    np.testing.assert_array_equal(r.command.feedback, rows["fb"])
    assert np.isnan(r.command.switching).all()  # not given: not recorded
    assert r.command.saturated.dtype == bool and r.command.saturated[:, 0].sum() == 100
    assert r.status.fault[-1] == {"kind": "NonFiniteVelocity", "joint": 2, "message": "measured velocity is not finite"}
    assert r.status.fault[0] is None
    np.testing.assert_allclose(r.status.step_duration, 1.5e-6)
    assert "200 samples" in repr(r.joint_state)


def test_the_pypi_mcap_reader_opens_a_zerog_record(tmp_path):
    path = tmp_path / "run.mcap"
    _, rows = write_run(path, steps=50)
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        topics = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        assert set(topics) == {"/metadata", "/joint_state", "/reference", "/command", "/controller_status"}
        for schema in topics.values():
            assert schema.encoding == "jsonschema"
            assert json.loads(schema.data)["type"] == "object"
        q = [json.loads(m.data)["q"] for _, c, m in reader.iter_messages(topics=["/joint_state"])]
        metadata = list(reader.iter_metadata())
    np.testing.assert_array_equal(np.array(q), rows["q"])
    assert metadata[0].name == "zerog" and metadata[0].metadata["controller"] == "pd_plus"


def test_write_record_and_csv_round_trips(tmp_path):
    src = tmp_path / "run.mcap"
    write_run(src, steps=30)
    r = zerog.read_record(src)
    again = tmp_path / "again.mcap"
    zerog.write_record(again, r)
    r2 = zerog.read_record(again)
    np.testing.assert_array_equal(r2.command.tau, r.command.tau)
    assert r2.status.fault == r.status.fault
    csv = tmp_path / "run.csv"
    zerog.write_csv(csv, r)
    r3 = zerog.read_csv(csv)
    np.testing.assert_array_equal(r3.joint_state.time_ns, r.joint_state.time_ns)
    np.testing.assert_array_equal(r3.joint_state.qd, r.joint_state.qd)
    np.testing.assert_array_equal(r3.reference.q, r.reference.q)
    np.testing.assert_array_equal(r3.command.saturated, r.command.saturated)
    assert r3.status is None
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:3] == ["t_ns", "t", "q_1"]


def test_a_file_cut_short_keeps_its_complete_part(tmp_path):
    path = tmp_path / "run.mcap"
    _, rows = write_run(path, steps=400, flush_interval=0.01)
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    r = zerog.read_record(cut)
    assert r.truncated and "truncated" in repr(r)
    n = len(r.joint_state.time_ns)
    assert 0 < n < 400
    np.testing.assert_array_equal(r.joint_state.q, rows["q"][:n])
    assert len(r.command.time_ns) == n  # steps are never split across chunks


def test_bad_files_raise_clear_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such record file"):
        zerog.read_record(tmp_path / "missing.mcap")
    text = tmp_path / "notes.txt"
    text.write_text("hello")
    with pytest.raises(zerog.RecordError, match="not an MCAP file"):
        zerog.read_record(text)
    path = tmp_path / "run.mcap"
    write_run(path, steps=100)
    damaged = bytearray(path.read_bytes())
    damaged[len(damaged) // 2] ^= 0xFF
    bad = tmp_path / "damaged.mcap"
    bad.write_bytes(bytes(damaged))
    with pytest.raises(zerog.RecordError, match="damaged MCAP file"):
        zerog.read_record(bad)


def test_writer_input_errors_name_the_argument(tmp_path):
    meta = zerog.RunMetadata(robot="two", joint_names=["a", "b"])
    with zerog.RecordWriter(tmp_path / "w.mcap", meta) as w:
        with pytest.raises(ValueError, match=r"q: expected shape \(2,\), got \(3,\)"):
            w.write_joint_state(0.0, [1, 2, 3], [1, 2])
        with pytest.raises(TypeError, match="qd: expected an array of real numbers"):
            w.write_joint_state(0.0, [1, 2], ["a", "b"])
        with pytest.raises(ValueError, match="t: expected a finite time"):
            w.write_joint_state(math.nan, [1, 2], [1, 2])
        with pytest.raises(ValueError, match="saturated: expected 2 flags"):
            w.write_command(0.0, [1, 2], saturated=[True])
    with pytest.raises(ValueError, match="unknown key"):
        zerog.RecordWriter(tmp_path / "x.mcap", {"robot": "r", "joint_names": ["a"], "colour": "red"})
    with pytest.raises(ValueError, match="the record writer is closed"):
        w.write_joint_state(0.0, [1, 2], [1, 2])
