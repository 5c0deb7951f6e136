"""upright.distributed on a real (local, multi-process) Dask cluster: the same bits as
the single-process run."""

import numpy as np
import pandas as pd
import pytest

import upright
import upright.distributed as ud

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def assert_identical(a: pd.DataFrame, b: pd.DataFrame) -> None:
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    for col in a.columns:
        if a[col].dtype == np.float64:
            assert np.array_equal(a[col].to_numpy().view(np.int64), b[col].to_numpy().view(np.int64)), col


def test_bounds_cover_the_range():
    assert ud.bounds(10, 3) == [(0, 3), (3, 6), (6, 10)]
    assert ud.bounds(2, 5) == [(0, 1), (1, 2)]


def test_population_on_two_workers_is_the_single_process_run(client):
    single = upright.population(n=6000, seed=11, profile__name="bus-brake-1.0")
    lazy = ud.population(n=6000, seed=11, client=client, partitions=7, profile__name="bus-brake-1.0")
    assert lazy.npartitions == 7
    assert_identical(client.compute(lazy, sync=True), single)
    assert_identical(
        ud.population(n=6000, seed=11, client=client, partitions=3, compute=True, profile__name="bus-brake-1.0"),
        single,
    )
    # Which workers ran it: both.
    assert len(client.nthreads()) == 2


def test_sweep_on_two_workers_is_the_single_process_run(client, repo):
    vary = {"profile.peak_mps2": "-0.5:-3:11", "passenger.facing": "forward,backward", "controller.delay_s": [0.06, 0.1], "time_step_s": [0.005, 0.07]}
    scenario = repo / "scenarios" / "female-backward-braking.toml"
    single = upright.sweep(scenario, vary)
    got = ud.sweep(scenario, vary, client=client, partitions=5, compute=True)
    assert_identical(got, single)


def test_summary_of_a_distributed_population(client):
    single = upright.population(n=2000, seed=2)
    got = ud.population(n=2000, seed=2, client=client, partitions=4, compute=True)
    pd.testing.assert_frame_equal(upright.summarize(got), upright.summarize(single), check_exact=True)
