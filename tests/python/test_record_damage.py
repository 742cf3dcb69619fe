"""Damaged records from Python: a flipped byte inside a zstd chunk no longer aborts the process
but is a typed RecordError naming the damage; read with accept_gaps=True the record lists what
was lost; Experiment.from_record refuses a damaged record unless told to accept the gaps; paths
that are not regular files are refused for what they are; bytes and os.PathLike paths work."""

import os
import struct
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

import zerog

CHUNK, DATA_END = 0x06, 0x0F
MAGIC_LEN = 8


def write_run(path, steps=100, flush_interval=0.01):
    meta = zerog.RunMetadata(robot="arm", joint_names=["a", "b"], start_time_ns=10**18)
    rng = np.random.default_rng(3)
    q = rng.normal(size=(steps, 2))
    with zerog.RecordWriter(path, meta, flush_interval=flush_interval) as w:
        for k in range(steps):
            w.write_joint_state(k * 1e-3, q[k], q[k] * 2, q[k] * 3)
    return q


def chunks(data):
    """Offsets of the top-level chunk records."""
    out, pos = [], MAGIC_LEN
    while pos + 9 <= len(data) and data[pos] != DATA_END:
        if data[pos] == CHUNK:
            out.append(pos)
        pos += 9 + struct.unpack_from("<Q", data, pos + 1)[0]
    return out


def flip_inside_zstd_chunk(data, which=3):
    """The file with one byte flipped in the middle of a chunk's zstd data."""
    pos = chunks(data)[which] + 9
    (name_len,) = struct.unpack_from("<I", data, pos + 28)
    size_at = pos + 32 + name_len
    assert bytes(data[pos + 32 : size_at]) == b"zstd"
    (size,) = struct.unpack_from("<Q", data, size_at)
    damaged = bytearray(data)
    damaged[size_at + 8 + size // 2] ^= 0x10
    return bytes(damaged)


@pytest.fixture
def damaged(tmp_path):
    path = tmp_path / "run.mcap"
    q = write_run(path)
    bad = tmp_path / "damaged.mcap"
    bad.write_bytes(flip_inside_zstd_chunk(path.read_bytes()))
    return bad, q


def test_the_process_survives_a_flipped_byte_in_a_zstd_chunk(damaged):
    bad, _ = damaged
    script = textwrap.dedent(
        f"""
        import zerog
        for read in (zerog.read_record, zerog.Experiment.from_record):
            try:
                read({str(bad)!r})
            except zerog.RecordError as e:
                assert "damaged chunk" in str(e), str(e)
                print("typed")
            else:
                raise SystemExit("no error for a damaged record")
        """
    )
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, (run.returncode, run.stderr)
    assert run.stdout.split() == ["typed", "typed"]


def test_accepting_gaps_lists_what_was_lost(damaged):
    bad, q = damaged
    r = zerog.read_record(bad, accept_gaps=True)
    assert r.damaged and not r.truncated and "damaged" in repr(r)
    t = r.joint_state.time_ns
    assert 80 <= len(t) < 100
    # What was read is what was written, sample for sample.
    np.testing.assert_array_equal(r.joint_state.q, q[t // 1_000_000])
    missing = sorted(set(range(0, 100_000_000, 1_000_000)) - set(t.tolist()))
    spans = [d for d in r.damage if d.bytes is not None]
    assert spans and all(isinstance(d, zerog.DamagedSpan) for d in r.damage)
    assert all(spans[0].start_ns <= m <= spans[0].end_ns for m in missing)
    assert spans[0].start == spans[0].start_ns * 1e-9
    assert any("/joint_state" in d.reason for d in r.damage)


def test_from_record_refuses_damage_unless_gaps_are_accepted(damaged):
    bad, _ = damaged
    with pytest.raises(zerog.RecordError, match="accept_gaps=True"):
        zerog.Experiment.from_record(bad)
    with pytest.warns(UserWarning, match="damaged record"):
        e = zerog.Experiment.from_record(bad, accept_gaps=True)
    assert 80 <= len(e) < 100
    # Its clock is kept as logged: nothing is interpolated across the lost span, and asking
    # to resample it anyway names the gap.
    assert not e.clock.resampled and e.clock.largest_gap > 0.005
    with pytest.warns(UserWarning, match="damaged record"):
        with pytest.raises(zerog.IdentifyError, match="a gap of"):
            zerog.Experiment.from_record(bad, accept_gaps=True, clock="resample")


def test_a_record_cut_short_reads_with_a_warning_in_from_record(tmp_path):
    path = tmp_path / "run.mcap"
    write_run(path)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size * 2 // 3])
    r = zerog.read_record(cut)
    assert r.truncated and not r.damaged
    with pytest.warns(UserWarning, match="truncated"):
        zerog.Experiment.from_record(cut)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        zerog.Experiment.from_record(path)  # an intact record: no warning


def test_paths_that_are_not_regular_files_are_refused(tmp_path):
    with pytest.raises(zerog.RecordError, match="is a directory"):
        zerog.read_record(tmp_path)
    with pytest.raises(zerog.RecordError, match="is a directory"):
        zerog.Experiment.from_record(tmp_path)
    with pytest.raises(zerog.RecordError, match="character device"):
        zerog.read_record("/dev/zero")
    fifo = tmp_path / "pipe.mcap"
    os.mkfifo(fifo)
    with pytest.raises(zerog.RecordError, match="FIFO"):
        zerog.read_record(fifo)
    meta = zerog.RunMetadata(robot="arm", joint_names=["a"])
    with pytest.raises(zerog.RecordError, match="FIFO"):
        zerog.RecordWriter(fifo, meta)


class _Where(os.PathLike):
    def __init__(self, path):
        self.path = path

    def __fspath__(self):
        return self.path


def test_bytes_and_pathlike_paths_are_accepted(tmp_path):
    path = tmp_path / "run.mcap"
    q = write_run(os.fsencode(path), steps=20)
    for given in (os.fsencode(path), _Where(str(path)), _Where(os.fsencode(path))):
        np.testing.assert_array_equal(zerog.read_record(given).joint_state.q, q)
        assert len(zerog.Experiment.from_record(given)) == 20
    again = tmp_path / "again.mcap"
    zerog.write_record(os.fsencode(again), zerog.read_record(path))
    np.testing.assert_array_equal(zerog.read_record(again).joint_state.q, q)
    with pytest.raises(TypeError, match="expected a str, bytes or os.PathLike"):
        zerog.read_record(42)


def test_errors_do_not_echo_the_file(tmp_path):
    junk = tmp_path / "passwd.mcap"
    junk.write_bytes(b"\x89MCAP0\r\n" + b"root:x:0:0:root:/root:/bin/bash\n" * 50)
    with pytest.raises(zerog.RecordError) as e:
        zerog.read_record(junk, accept_gaps=True)
    assert "/bin/bash" not in str(e.value) and "root:x" not in str(e.value)
