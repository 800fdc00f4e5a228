"""Distributed Monte Carlo for real (issue 10): an execution study on a Dask LocalCluster with two
worker processes gives exactly the serial results (every run is seeded from (seed, run) alone)."""

from __future__ import annotations

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from rdkbook.execution.execute import monte_carlo  # noqa: E402
from rdkbook.planning.maps import EXAMPLE_GOAL, EXAMPLE_START, example_map  # noqa: E402
from rdkbook.planning.planner import plan  # noqa: E402


def test_monte_carlo_on_a_local_cluster_is_the_serial_run():
    world = example_map()
    p = plan(world, EXAMPLE_START, EXAMPLE_GOAL, mu=5.0)
    assert p.found
    serial = monte_carlo(p, world, 4, seed=3, jobs=1, keep_trajectories=True)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        pids = set(client.run(lambda: __import__("os").getpid()).values())
        assert len(pids) == 2 and __import__("os").getpid() not in pids   # two real worker processes
        with distributed.get_task_stream(client) as stream:
            remote = monte_carlo(p, world, 4, seed=3, executor=client.get_executor(), keep_trajectories=True,
                                 batch=1)
    assert len(stream.data) == 4                                            # every batch ran on a worker
    assert [(e.run, e.success, e.collided, e.completed, e.time) for e in remote] == \
           [(e.run, e.success, e.collided, e.completed, e.time) for e in serial]
    for a, b in zip(remote, serial):
        for field in ("t", "x", "y", "theta"):
            assert np.array_equal(getattr(a.trajectory, field), getattr(b.trajectory, field))
    # and a different seed is a different study (the comparison above can fail)
    other = monte_carlo(p, world, 1, seed=4, jobs=1, keep_trajectories=True)
    assert not np.array_equal(other[0].trajectory.x, serial[0].trajectory.x)
