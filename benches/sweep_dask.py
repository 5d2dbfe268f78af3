#!/usr/bin/env python3
"""A sweep of 10^6 runs × 1000 samples, metrics only: on a 2-worker Dask
LocalCluster against the local sweep on the same cores, and the time per run
against the chunk size (so a user can choose ``chunk_runs``).

The work: Nemec & Zlajpah's printed G(z) at 10 ms, the incremental PI of Nemec & Zlajpah 1994 eq. 9
(ξ = 0.997) on a grid of K_f in [0.01, 0.2] rad/N × K_se in [100, 1000]
N/rad (1000 × 1000 by default), a 70 N step, 1000 samples per run, the step
metrics of every run kept, no traces.

    python benches/sweep_dask.py [--side 1000] [--repeat 3] [--chunks 1000,10000,100000]

The cluster: ``LocalCluster(n_workers=2, threads_per_worker=1,
processes=True, host="127.0.0.1", dashboard_address=None)``, started once
and warmed with one small sweep before timing. Local: ``forcectl.sweep(...,
threads=2)``. Each repeat times the local sweep and then the cluster's at
every chunk size, so that a load that comes and goes on a shared host
weighs on both alike; a figure is the median of ``--repeat`` times, and an
overhead the median of the repeats' ratios of the cluster's time to the
local time of the same repeat. The first lines name the machine
(processor, cores, vector extensions), the date and the load average
before and after the run, for BENCHMARKS.md. The script is not run by
scripts/test.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import time
from typing import Callable, Dict, List

import numpy as np
from distributed import Client, LocalCluster

import forcectl


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def isa() -> str:
    """The vector extensions the sweep dispatches on, as /proc/cpuinfo lists them."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            flags = next((line.split(":", 1)[1].split() for line in f if line.startswith("flags")), [])
    except OSError:
        return "unknown"
    return ", ".join(x for x in ("avx2", "fma", "avx512f") if x in flags) or "none of avx2, fma, avx512f"


def timed(f: Callable[[], object]) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--side", type=int, default=1000, help="grid side: side² runs (default 1000: 10^6 runs)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--chunks", default="1000,10000,100000", help="chunk sizes, runs, comma-separated")
    args = ap.parse_args()

    print(f"# {cpu_name()}, {os.cpu_count()} logical cores, {isa()}, {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC")
    print(f"# load average before: {os.getloadavg()}")
    gains = np.linspace(0.01, 0.2, args.side)
    stiffness = np.linspace(100.0, 1000.0, args.side)
    runs = args.side * args.side
    kw = dict(gain=gains, stiffness=stiffness, samples=1000, traces=False, progress=False)

    chunks = [int(c) for c in args.chunks.split(",")]
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    )
    client = Client(cluster)
    try:
        forcectl.sweep(gain=gains[:10], samples=1000, traces=False, client=client, progress=False)
        base = forcectl.sweep(threads=2, **kw)  # type: ignore[arg-type]
        for chunk in chunks:
            remote = forcectl.sweep(client=client, chunk_runs=chunk, **kw)  # type: ignore[arg-type]
            assert base.metrics is not None and remote.metrics is not None
            assert all(base.metrics[m].tobytes() == remote.metrics[m].tobytes() for m in base.metrics.fields)
        local: List[float] = []
        times: Dict[int, List[float]] = {c: [] for c in chunks}
        for _ in range(args.repeat):
            local.append(timed(lambda: forcectl.sweep(threads=2, **kw)))  # type: ignore[arg-type]
            for chunk in chunks:
                times[chunk].append(timed(lambda: forcectl.sweep(client=client, chunk_runs=chunk, **kw)))  # type: ignore[arg-type]
    finally:
        client.close()
        cluster.close()
    t_local = statistics.median(local)
    print(f"local, 2 threads: {t_local:.3f} s, {t_local / runs * 1e9:.0f} ns per run (times: {', '.join(f'{t:.2f}' for t in local)})")
    print("chunk_runs | time | per run | cluster / local (median of repeats) | times, s")
    for chunk in chunks:
        t = statistics.median(times[chunk])
        ratio = statistics.median(c / l for c, l in zip(times[chunk], local))
        print(f"{chunk} | {t:.3f} s | {t / runs * 1e9:.0f} ns | {ratio:.3f} | {', '.join(f'{x:.2f}' for x in times[chunk])}")
    print(f"# load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
