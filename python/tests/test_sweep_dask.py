"""Sweeps on a real ``dask.distributed.LocalCluster`` of 2 worker processes
(loopback only, started and closed here): the result is bit for bit the
local sweep's, whatever the chunking, eager or lazy; plants and laws are
sent to the workers; ``to_xarray`` labels the grid."""

from __future__ import annotations

import os
import pickle
import signal
import time
from typing import Iterator

import dask.array as da
import numpy as np
import pytest
from distributed import Client, Future, LocalCluster, futures_of, wait

import forcectl

GAINS = np.array([0.02, 0.04, 0.06, 0.08, 0.1])
STIFFNESS = np.array([200.0, 350.0, 500.0])


#: Each worker's memory limit (Dask pauses a worker at 80 % and kills it at
#: 95 %): the Zarr test's traces exceed it.
MEMORY_LIMIT = 250e6


@pytest.fixture(scope="module")
def client() -> Iterator[Client]:
    cluster = LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        worker_dashboard_address=None,
        memory_limit=MEMORY_LIMIT,
        # No dashboard; the scheduler's HTTP endpoints on a free loopback port.
        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
    )
    c = Client(cluster, timeout="60s")
    try:
        yield c
    finally:
        c.close(timeout=30)
        cluster.close(timeout=30)


def assert_identical(a: forcectl.SweepResult, b: forcectl.SweepResult) -> None:
    assert a.shape == b.shape and a.period == b.period
    assert a.force is not None and b.force is not None
    assert a.force.dtype == b.force.dtype
    assert a.force.tobytes() == b.force.tobytes()
    assert a.metrics is not None and b.metrics is not None
    for m in a.metrics.fields:
        assert a.metrics[m].tobytes() == b.metrics[m].tobytes(), m


@pytest.mark.parametrize("chunk_runs", [1, 4, 1000])
def test_a_cluster_sweep_is_the_local_sweep_bit_for_bit(client: Client, chunk_runs: int) -> None:
    local = forcectl.sweep(gain=GAINS, stiffness=STIFFNESS, duration=1.0)
    done = []
    remote = forcectl.sweep(
        gain=GAINS,
        stiffness=STIFFNESS,
        duration=1.0,
        client=client,
        chunk_runs=chunk_runs,
        threads=2,
        callback=lambda d, n: done.append((d, n)),
    )
    assert_identical(local, remote)
    # Progress as chunks finish, ending at every run.
    assert done[-1] == (15, 15) and len(done) == -(-15 // chunk_runs)
    assert [d for d, _ in done] == sorted(d for d, _ in done)


def test_a_plant_pickles_and_a_sweep_on_it_runs_on_the_cluster(client: Client) -> None:
    plant = forcectl.TfPlant.riko106().delayed(2)
    copy = pickle.loads(pickle.dumps(plant))
    np.testing.assert_array_equal(copy.num, plant.num)
    np.testing.assert_array_equal(copy.den, plant.den)
    assert copy.period == plant.period
    u = np.sin(np.arange(50) * 0.3)
    assert forcectl.TfPlant(plant.num, plant.den, plant.period).run(u).tobytes() == copy.run(u).tobytes()

    kw = dict(gain=GAINS[:3], xi=np.array([0.99, 0.997]), samples=120, dtype=np.float32)
    local = forcectl.sweep(plant, **kw)  # type: ignore[arg-type]
    remote = forcectl.sweep(plant, client=client, chunk_runs=2, **kw)  # type: ignore[arg-type]
    assert_identical(local, remote)
    assert remote.force is not None and remote.force.dtype == np.float32


def test_paired_runs_and_metrics_only(client: Client) -> None:
    kw = dict(gain=GAINS, stiffness=np.linspace(300, 400, 5), grid=False, traces=False, duration=0.5)
    local = forcectl.sweep(**kw)  # type: ignore[arg-type]
    remote = forcectl.sweep(client=client, chunk_runs=2, **kw)  # type: ignore[arg-type]
    assert remote.force is None and remote.shape == (5,)
    assert local.metrics is not None and remote.metrics is not None
    for m in local.metrics.fields:
        assert local.metrics[m].tobytes() == remote.metrics[m].tobytes(), m
    with pytest.raises(ValueError, match="`out` cannot be given with `client`"):
        forcectl.sweep(gain=GAINS, client=client, out=np.zeros((5, 300)))
    with pytest.raises(ValueError, match="`lazy` needs a `client`"):
        forcectl.sweep(gain=GAINS, lazy=True)
    with pytest.raises(ValueError, match="cannot be given with `lazy`"):
        forcectl.sweep(gain=GAINS, client=client, lazy=True, callback=lambda d, n: None)
    with pytest.raises(forcectl.ConfigError, match="chunk_runs"):
        forcectl.sweep(gain=GAINS, client=client, chunk_runs=0)


def test_to_xarray_names_the_grid() -> None:
    r = forcectl.sweep(gain=GAINS, stiffness=STIFFNESS, force_ref=50.0, duration=0.5)
    ds = r.to_xarray()
    assert ds["force"].dims == ("gain", "stiffness", "time")
    assert ds["force"].shape == (5, 3, len(r.time))
    np.testing.assert_array_equal(ds["gain"].values, GAINS)
    np.testing.assert_array_equal(ds["stiffness"].values, STIFFNESS)
    assert ds["gain"].attrs["units"] == "rad/N" and ds["stiffness"].attrs["units"] == "N/rad"
    assert ds["time"].attrs["units"] == "s" and ds["force"].attrs["units"] == "N"
    assert ds["overshoot_pct"].attrs["units"] == "%" and ds["rise_time"].attrs["units"] == "s"
    assert ds.attrs["force_ref"] == 50.0 and ds.attrs["xi"] == 0.997
    # Selecting by value gives the run of that gain and stiffness.
    run = ds["force"].sel(gain=0.06, stiffness=350.0).values
    assert r.force is not None
    assert run.tobytes() == r.force[2, 1].tobytes()
    assert r.metrics is not None
    assert float(ds["peak"].sel(gain=0.1, stiffness=500.0)) == r.metrics.peak[4, 2]
    paired = forcectl.sweep(gain=GAINS, stiffness=STIFFNESS[[0, 1, 2, 0, 1]], grid=False, traces=False).to_xarray()
    assert paired["peak"].dims == ("run",) and "force" not in paired
    np.testing.assert_array_equal(paired["stiffness"].values, STIFFNESS[[0, 1, 2, 0, 1]])
    assert paired["stiffness"].dims == ("run",)


def test_a_worker_killed_mid_sweep_is_replaced_and_the_result_is_complete(client: Client) -> None:
    kw = dict(gain=np.linspace(0.02, 0.1, 8), stiffness=STIFFNESS, duration=20.0)
    local = forcectl.sweep(**kw)  # type: ignore[arg-type]
    before = client.run(os.getpid)
    victim = sorted(before.values())[0]
    killed = []

    def kill_one(done: int, total: int) -> None:
        # After the first chunk, while the others are queued or running.
        if not killed:
            os.kill(victim, signal.SIGKILL)
            killed.append(done)

    remote = forcectl.sweep(client=client, chunk_runs=1, callback=kill_one, **kw)  # type: ignore[arg-type]
    assert killed and killed[0] < 24
    assert_identical(local, remote)
    # The nanny started a new worker in place of the killed one.
    client.wait_for_workers(2, timeout=60)
    after = set(client.run(os.getpid).values())
    assert victim not in after and len(after) == 2


def test_traces_larger_than_a_workers_memory_go_to_zarr_chunk_by_chunk(
    client: Client, tmp_path: "os.PathLike[str]"
) -> None:
    # 512 runs × 100 000 samples of float64: 410 MB of traces, against
    # workers limited to 250 MB each, 12.8 MB a chunk.
    gains = np.linspace(0.02, 0.1, 64)
    stiffness = np.linspace(200.0, 550.0, 8)
    kw = dict(gain=gains, stiffness=stiffness, samples=100_000)
    store = os.path.join(os.fspath(tmp_path), "traces.zarr")
    r = forcectl.sweep(client=client, chunk_runs=16, traces=f"zarr://{store}", **kw)  # type: ignore[arg-type]
    assert r.force is not None and r.force.shape == (64, 8, 100_000)
    assert r.force.nbytes > MEMORY_LIMIT  # more than a worker may hold: never held at once
    # Lazy: a row read from the store equals the local sweep of that row, bit for bit.
    for i in [0, 37, 63]:
        local = forcectl.sweep(gain=gains[i : i + 1], stiffness=stiffness, samples=100_000)
        assert local.force is not None and local.metrics is not None and r.metrics is not None
        assert np.asarray(r.force[i]).tobytes() == local.force[0].tobytes()
        assert r.metrics.peak[i].tobytes() == local.metrics.peak[0].tobytes()
    ds = r.to_xarray()
    assert ds["force"].dims == ("gain", "stiffness", "time") and ds["force"].chunks is not None
    assert float(ds["force"].sel(gain=gains[37], stiffness=stiffness[3]).isel(time=-1)) == float(r.force[37, 3, -1])
    with pytest.raises(ValueError, match="needs a `client`"):
        forcectl.sweep(gain=gains[:2], traces=f"zarr://{store}")
    with pytest.raises(ValueError, match="zarr://PATH"):
        forcectl.sweep(gain=gains[:2], traces="s3://bucket", client=object())


def test_a_split_joint_sweep_on_the_cluster_is_the_local_one_bit_for_bit(client: Client) -> None:
    joint = forcectl.SplitJoint(params={"k_p": 30.0}, exchange_delay=2)
    kw = dict(gain=np.array([0.03, 0.06]), stiffness=np.array([300.0, 400.0]), duration=0.5)
    local = forcectl.sweep(joint, **kw)  # type: ignore[arg-type]
    remote = forcectl.sweep(joint, client=client, chunk_runs=1, **kw)  # type: ignore[arg-type]
    assert_identical(local, remote)
    # The override reached the workers: the default joint's runs differ.
    default = forcectl.sweep(forcectl.SplitJoint(), **kw)  # type: ignore[arg-type]
    assert default.force is not None and remote.force is not None
    assert default.force.tobytes() != remote.force.tobytes()


# Dask may hand arrays over as unaligned views into its message buffers,
# which the laws refuse: the helpers copy them (as `_dask.run_chunk` does).
def _run_pi(law: forcectl.IncrementalPi, errors: "np.ndarray") -> "np.ndarray":
    return law.run(np.array(errors, copy=True))


def _run_outer(law: forcectl.OuterLaw, force: "np.ndarray") -> "np.ndarray":
    return law.run(8.0, np.array(force, copy=True))


def test_laws_sent_to_the_workers_step_as_here(client: Client) -> None:
    rng = np.random.default_rng(11)
    errors = rng.normal(0.0, 20.0, size=(300, 2))
    pi = forcectl.IncrementalPi([0.06, 0.002], [0.997, 0.5], max=[0.5, 0.01], max_rate=[10.0, 0.2])
    pi.run(errors[:50])  # mid-run: its state goes along
    outer = forcectl.OuterLaw(kp=0.001, ki=0.0001, kd=1e-5, max=0.05, integral_max=0.01)
    force = 5.0 + rng.normal(0.0, 2.0, size=(300, 1))
    got_pi = client.submit(_run_pi, pi, errors[50:], pure=False).result()
    got_outer = client.submit(_run_outer, outer, force, pure=False).result()
    # Run here after the copies left: the workers' results are these, bit for bit.
    assert got_pi.tobytes() == pi.run(errors[50:]).tobytes()
    assert got_outer.tobytes() == outer.run(8.0, force).tobytes()


def test_a_lazy_sweep_stays_on_the_cluster_until_computed(client: Client, monkeypatch: pytest.MonkeyPatch) -> None:
    kw = dict(gain=GAINS, stiffness=STIFFNESS, duration=1.0)
    local = forcectl.sweep(**kw)  # type: ignore[arg-type]

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("a result came back before compute")

    monkeypatch.setattr(Client, "gather", refuse)
    monkeypatch.setattr(Future, "result", refuse)
    lazy = forcectl.sweep(client=client, chunk_runs=4, lazy=True, **kw)  # type: ignore[arg-type]
    assert lazy.lazy
    assert isinstance(lazy.force, da.Array) and lazy.force.shape == (5, 3, len(local.time))
    assert lazy.metrics is not None and all(isinstance(v, da.Array) for v in lazy.metrics.values())
    ds = lazy.to_xarray()
    assert ds["force"].chunks is not None and ds["peak"].chunks is not None
    assert ds["force"].dims == ("gain", "stiffness", "time")
    # The chunks run on the workers and their results are held there.
    held = futures_of(lazy.force)
    assert len(held) == 4  # 15 runs in chunks of 4
    wait(held)
    assert all(client.who_has(held)[f.key] for f in held)
    monkeypatch.undo()

    got = lazy.compute()
    assert not got.lazy and local.metrics is not None
    assert_identical(local, got)
    eager = local.to_xarray()
    computed = ds.compute()
    for name in eager.data_vars:
        assert computed[name].values.tobytes() == eager[name].values.tobytes(), name
    table = lazy.to_pandas()
    assert table["peak"].to_numpy().tobytes() == local.metrics.peak.ravel().tobytes()
    # Metrics only: every metric lazy, no force.
    only = forcectl.sweep(client=client, chunk_runs=2, lazy=True, traces=False, **kw)  # type: ignore[arg-type]
    assert only.force is None and only.lazy
    assert local.metrics is not None
    done = only.compute().metrics
    assert done is not None
    for m in local.metrics.fields:
        assert done[m].tobytes() == local.metrics[m].tobytes(), m


def _chunk_keys(client: Client) -> "set[str]":
    """The keys of the sweep chunks the scheduler holds."""

    def keys(dask_scheduler: "object") -> "list[str]":
        return [str(k) for k in dask_scheduler.tasks if str(k).startswith("run_chunk")]  # type: ignore[attr-defined]

    return set(client.run_on_scheduler(keys))


def test_ctrl_c_cancels_the_chunks_on_the_cluster(client: Client) -> None:
    # 40 chunks of 5000 runs × 20 000 samples, metrics only: many seconds
    # of work, interrupted when the first chunk is in.
    before = _chunk_keys(client)
    seen = []

    def interrupt(done: int, total: int) -> None:
        seen.append(done)
        os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C delivers it

    with pytest.raises(KeyboardInterrupt) as info:
        forcectl.sweep(
            gain=np.linspace(0.01, 0.2, 400),
            stiffness=np.linspace(100.0, 1000.0, 500),
            samples=20_000,
            traces=False,
            client=client,
            chunk_runs=5000,
            callback=interrupt,
        )
    assert seen and seen[0] == 5000 and seen[-1] < 200_000
    # The interrupted sweep's futures are still referenced (by the traceback
    # in `info`), so only a cancel takes their chunks off the scheduler.
    assert info.value.__traceback__ is not None
    deadline = time.monotonic() + 60.0
    while _chunk_keys(client) - before and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _chunk_keys(client) - before
    # The cluster still works afterwards.
    assert forcectl.sweep(gain=GAINS, duration=0.1, client=client, chunk_runs=2).runs == 5


def _threads_taken(threads: int) -> int:
    """In a worker: the thread count a chunk hands the Rust sweep for ``threads``."""
    from forcectl import _dask, _forcectl

    taken = []
    real = _forcectl.sweep_step

    def record(*args: object, threads: int, **kwargs: object) -> object:
        taken.append(threads)
        return real(*args, threads=threads, **kwargs)  # type: ignore[arg-type]

    _dask._forcectl.sweep_step = record  # type: ignore[assignment]
    try:
        options = dict(duration=0.1, band=0.02, traces=False, metrics=True, single=False)
        _dask.run_chunk(None, {"gain": np.array([0.05, 0.06])}, threads, options)
    finally:
        _dask._forcectl.sweep_step = real  # type: ignore[assignment]
    return taken[0]


@pytest.mark.parametrize("threads", [0, 1, 2, 8])
def test_a_chunk_takes_no_more_threads_than_its_worker_has(client: Client, threads: int) -> None:
    # The workers have one thread each: 0 (all) and anything above 1 give 1.
    assert client.submit(_threads_taken, threads, pure=False).result() == 1
