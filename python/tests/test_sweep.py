"""`mavguide.sweep`: batches over maps and a grid of settings, chunked into tasks, here or on
a Dask cluster, gathered into one DataFrame that is the same whichever way it ran."""

import os

import distributed
import pandas as pd
import pytest

import mavguide

MAPS = ["examples/single-building.geojson", "examples/set-environment.geojson"]
AREA = (-200, -200, 200, 200)
GRID = {"guidance.mode": ["thesis", "enhanced"], "sensor.range_m": [20, 30]}


@pytest.fixture(scope="module")
def local():
    return mavguide.sweep(maps=MAPS, grid=GRID, spacing=100, area=AREA)


def test_a_sweep_is_its_batches_side_by_side(local):
    assert list(local.columns[:3]) == ["map", "guidance.mode", "sensor.range_m"]
    points = local.groupby(["map", "guidance.mode", "sensor.range_m"], sort=False).size()
    assert len(points) == 2 * 2 * 2
    assert [os.path.basename(m) for m in local["map"].unique()] == [os.path.basename(m) for m in MAPS]
    # Each point is the batch flown alone with those settings.
    for (path, mode, range_m), rows in local.groupby(
        ["map", "guidance.mode", "sensor.range_m"], sort=False
    ):
        alone = mavguide.batch(map=path, guidance=mode, range=range_m, spacing=100, area=AREA)
        pd.testing.assert_frame_equal(rows.iloc[:, 3:].reset_index(drop=True), alone)


def test_chunks_do_not_change_the_result(local):
    pd.testing.assert_frame_equal(
        mavguide.sweep(maps=MAPS, grid=GRID, spacing=100, area=AREA, chunks=3), local
    )


def test_a_sweep_on_a_two_worker_dask_cluster_is_the_local_one(local):
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        remote = mavguide.sweep(
            maps=MAPS, grid=GRID, spacing=100, area=AREA, chunks=3, threads=1, client=client
        )
    pd.testing.assert_frame_equal(remote, local)


def test_bad_sweeps_are_input_errors():
    with pytest.raises(mavguide.InputError, match="no map given"):
        mavguide.sweep(maps=[])
    with pytest.raises(mavguide.InputError, match="`sensor.range_m` has no value"):
        mavguide.sweep(maps=MAPS, grid={"sensor.range_m": []})
    with pytest.raises(mavguide.InputError, match="chunks must be"):
        mavguide.sweep(maps=MAPS, chunks=0)
    with pytest.raises(mavguide.InputError, match="not read from a file"):
        mavguide.sweep(maps=[mavguide.World.from_polygons([[(0, 0), (1, 0), (1, 1)]])])
    with pytest.raises(mavguide.ScenarioError, match="rnage_m"):
        mavguide.sweep(maps=MAPS, grid={"sensor.rnage_m": [3]}, spacing=100, area=AREA)
