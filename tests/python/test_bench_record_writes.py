"""The bench's background record writes: every record lands as written, and a write that fails
is raised (at the next submit or at the end), never lost."""

import numpy as np
import pytest

import zerog
from zerog.bench.record_writes import RecordWrites
from test_record_mcap import write_run


@pytest.fixture
def record(tmp_path):
    write_run(tmp_path / "source.mcap", steps=300)
    return zerog.read_record(tmp_path / "source.mcap")


def test_every_record_is_on_disk_and_equal_when_the_block_ends(tmp_path, record):
    paths = [tmp_path / f"run{k}.mcap" for k in range(5)]
    with RecordWrites(threads=2) as writes:
        for path in paths:
            writes.submit(path, record)
    for path in paths:
        again = zerog.read_record(path)
        np.testing.assert_array_equal(again.joint_state.q, record.joint_state.q)
        np.testing.assert_array_equal(again.command.tau, record.command.tau)
        assert again.status.fault == record.status.fault


def test_a_failed_write_is_raised_at_the_end(tmp_path, record):
    with pytest.raises(OSError, match="missing"):
        with RecordWrites() as writes:
            writes.submit(tmp_path / "missing" / "run.mcap", record)


def test_a_failed_write_is_raised_at_the_next_submit(tmp_path, record):
    writes = RecordWrites(threads=1)
    with writes:
        writes.submit(tmp_path / "missing" / "run.mcap", record)
        writes._pending[0].exception()  # wait until it has failed
        with pytest.raises(OSError, match="missing"):
            writes.submit(tmp_path / "next.mcap", record)


def test_an_error_in_the_block_is_what_the_caller_sees(tmp_path, record):
    with pytest.raises(KeyError, match="the caller's"):
        with RecordWrites() as writes:
            writes.submit(tmp_path / "run.mcap", record)
            raise KeyError("the caller's")
