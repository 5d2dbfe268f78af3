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
threads=2)``. Each figure is the median of ``--repeat`` calls. The first
lines name the machine (processor, cores), the date and the load average
before and after the run, for BENCHMARKS.md: take figures only on a quiet
machine. The script is not run by scripts/test.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import time
from typing import Callable, List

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


def median_time(f: Callable[[], object], repeat: int) -> float:
    times: List[float] = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--side", type=int, default=1000, help="grid side: side² runs (default 1000: 10^6 runs)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--chunks", default="1000,10000,100000", help="chunk sizes, runs, comma-separated")
    args = ap.parse_args()

    print(f"# {cpu_name()}, {os.cpu_count()} logical cores, {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC")
    print(f"# load average before: {os.getloadavg()}")
    gains = np.linspace(0.01, 0.2, args.side)
    stiffness = np.linspace(100.0, 1000.0, args.side)
    runs = args.side * args.side
    kw = dict(gain=gains, stiffness=stiffness, samples=1000, traces=False, progress=False)

    local = median_time(lambda: forcectl.sweep(threads=2, **kw), args.repeat)  # type: ignore[arg-type]
    print(f"local, 2 threads: {local:.3f} s, {local / runs * 1e9:.0f} ns per run")

    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    )
    client = Client(cluster)
    try:
        forcectl.sweep(gain=gains[:10], samples=1000, traces=False, client=client, progress=False)
        base = forcectl.sweep(threads=2, **kw)  # type: ignore[arg-type]
        print("chunk_runs | time | per run | overhead against local")
        for chunk in (int(c) for c in args.chunks.split(",")):
            remote = forcectl.sweep(client=client, chunk_runs=chunk, **kw)  # type: ignore[arg-type]
            assert base.metrics is not None and remote.metrics is not None
            assert all(base.metrics[m].tobytes() == remote.metrics[m].tobytes() for m in base.metrics.fields)
            t = median_time(lambda: forcectl.sweep(client=client, chunk_runs=chunk, **kw), args.repeat)  # type: ignore[arg-type]
            print(f"{chunk} | {t:.3f} s | {t / runs * 1e9:.0f} ns | {100 * (t / local - 1):+.1f} %")
    finally:
        client.close()
        cluster.close()
    print(f"# load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
