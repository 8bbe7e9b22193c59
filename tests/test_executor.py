"""The executor interface: local processes and Dask (LocalCluster) give the same results."""

from __future__ import annotations

import pytest

from gantry.errors import ConfigError
from gantry.executor import LocalExecutor, make_executor


def _square(x: int) -> int:
    return x * x


def test_local_serial_and_parallel_agree():
    items = list(range(7))
    expected = [x * x for x in items]  # analytic
    assert LocalExecutor(jobs=1).map(_square, items) == expected
    done = []
    assert LocalExecutor(jobs=2).map(_square, items, on_done=done.append) == expected
    assert sorted(done) == items


def test_dask_local_cluster():
    pytest.importorskip("distributed")
    ex = make_executor("dask", jobs=2)
    try:
        assert ex.map(_square, [1, 2, 3, 4]) == [1, 4, 9, 16]
    finally:
        ex.close()


def test_unknown_executor():
    with pytest.raises(ConfigError, match="allowed: 'local', 'dask'"):
        make_executor("slurm")
    with pytest.raises(ConfigError, match="only valid with --executor dask"):
        make_executor("local", scheduler="tcp://x:1")


def _sleep_or_fail(x: int) -> int:
    import time

    if x == 0:
        raise ValueError("item 0 fails")
    time.sleep(60)
    return x


def _die(x: int) -> int:
    import os

    os._exit(7)


def test_an_error_ends_the_other_workers_at_once():
    import time

    t0 = time.monotonic()
    with pytest.raises(ValueError, match="item 0 fails"):
        LocalExecutor(jobs=2).map(_sleep_or_fail, [0, 1])
    assert time.monotonic() - t0 < 15.0          # the sleeping worker was terminated, not awaited (60 s)


def test_a_dying_worker_is_an_error_not_a_hang():
    from gantry.executor import WorkerDiedError

    with pytest.raises(WorkerDiedError, match="exit code 7"):
        LocalExecutor(jobs=1, isolate=True).map(_die, [1])


def test_isolated_single_item_runs_in_a_worker():
    import os

    assert LocalExecutor(jobs=1, isolate=True).map(_pid, [0]) != [os.getpid()]
    assert LocalExecutor(jobs=1).map(_pid, [0]) == [os.getpid()]


def _pid(_: int) -> int:
    import os

    return os.getpid()
