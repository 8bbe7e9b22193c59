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
