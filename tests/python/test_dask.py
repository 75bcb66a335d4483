"""Sweeps on Dask distributed: a local cluster of two worker processes, started and stopped by the
test, runs the package unchanged on each worker. Consistency check: the same numbers, outcomes and
messages as the local sweep (mixedloop.sweep) of the same variants."""
import numpy as np
import pytest

import mixedloop as ml

distributed = pytest.importorskip("dask.distributed", reason="pip install 'dask[distributed]'")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as c:
        yield c


def assert_same(a, b):
    assert a.parameter_paths == b.parameter_paths
    assert np.array_equal(a.parameter_values, b.parameter_values)
    assert a.outcomes == b.outcomes
    assert list(a.tables) == list(b.tables)
    for name in a.tables:
        assert a[name].labels == b[name].labels
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name


def test_dask_sweep_gives_the_local_sweep(client, repo):
    path = repo / "data" / "kulkarni1985" / "config.json"
    parameters = {"motion.driven[0].velocity": np.linspace(-20, 20, 9),
                  "links[7].mass": [5.0, 10.0, -1.0, 15.0],  # -1: a variant the file checks refuse
                  "joints[7].dh.a": [2.4, 2.6]}
    local = ml.sweep(path, parameters)
    remote = ml.dask_sweep(path, parameters, client=client, parts=5)
    assert remote.variants == 72
    assert_same(local, remote)
    # The refused variants are numbered as in the whole sweep, not within their part.
    bad = [v for v, o in enumerate(remote.outcomes) if not o.ok]
    assert len(bad) == 18
    assert all(remote.outcomes[v].message.startswith(f"variant {v}: ") for v in bad)


def test_dask_sweep_reports_a_dead_point_as_the_local_sweep(client, repo):
    path = repo / "data" / "invalid" / "dead_point_step3.json"
    parameters = {"motion.driven[0].increment": [0.1, 0.25, 0.2, 0.05, 0.3]}
    local = ml.sweep(path, parameters, combination="zip")
    remote = ml.dask_sweep(path, parameters, combination="zip", client=client, parts=3)
    assert_same(local, remote)
    assert remote.outcomes[1].status == "numerical"
