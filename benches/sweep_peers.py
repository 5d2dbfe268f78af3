#!/usr/bin/env python3
"""10 000 force step responses of 1000 samples: forcectl.sweep beside its peers.

The work: Nemec & Zlajpah's printed G(z) at 10 ms, the incremental PI of Nemec & Zlajpah 1994 eq. 9
(ξ = 0.997) on a grid of K_f in [0.01, 0.2] rad/N × K_se in [100, 1000] N/rad
(100 × 100), a 70 N force step, 1000 samples per run, every force trace kept.

Peers, each timed in this one process (median of --repeat runs):

- ``forcectl.sweep`` (Rust: 16 runs per instruction stream, all cores, GIL
  released), with and without the per-run step metrics, into a buffer
  reused from run to run (``out=``), with ``float32`` traces (fresh and
  into a reused buffer), and with the metrics only (no traces);
- hand-written batched NumPy: all runs as one vector per signal, stepped tick
  by tick with the same operations (unilateral contact, PI, output limits,
  transposed direct form II), checked against forcectl;
- python-control: ``control.feedback`` + ``forced_response`` per run;
- ``scipy.signal.dlsim`` of the closed loop per run.

python-control and dlsim simulate the linear loop (no contact loss, no
limits), which is the same response wherever the loop is stable. They are
slow, so by default they run on --subset runs and their time is scaled to
10 000 runs (marked "scaled" in the table); --full runs them on all.

    python benches/sweep_peers.py [--repeat 5] [--subset 500] [--full]

The first lines name the machine (processor, cores), the date and the load
average before and after the run, for BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import time
from typing import Callable, List, Tuple

import numpy as np

import forcectl

NUM = np.array([0.0, 0.0221, -0.0180, -0.0029, -0.00007])
DEN = np.array([1.0, -1.4488, 0.4738, -0.0005, -0.00004])
XI = 0.997
F_REF = 70.0
SAMPLES = 1000
PERIOD = 0.01
MAX_COMMAND = 100.0
MAX_RATE = 1e4

GAINS = np.linspace(0.01, 0.2, 100)
STIFFNESS = np.linspace(100.0, 1000.0, 100)


def grid() -> Tuple[np.ndarray, np.ndarray]:
    g, k = np.meshgrid(GAINS, STIFFNESS, indexing="ij")
    return g.ravel(), k.ravel()


def run_forcectl(metrics: bool) -> np.ndarray:
    r = forcectl.sweep(gain=GAINS, stiffness=STIFFNESS, samples=SAMPLES, metrics=metrics, progress=False)
    assert r.force is not None
    return r.force.reshape(-1, SAMPLES)


BUFFER = np.empty(len(GAINS) * len(STIFFNESS) * SAMPLES)


def run_forcectl_into_buffer() -> np.ndarray:
    r = forcectl.sweep(gain=GAINS, stiffness=STIFFNESS, samples=SAMPLES, metrics=False, progress=False, out=BUFFER)
    assert r.force is not None
    return r.force.reshape(-1, SAMPLES)


def run_forcectl_float32() -> np.ndarray:
    r = forcectl.sweep(
        gain=GAINS, stiffness=STIFFNESS, samples=SAMPLES, metrics=False, progress=False, dtype=np.float32
    )
    assert r.force is not None
    return r.force.reshape(-1, SAMPLES)


BUFFER32 = np.empty(len(GAINS) * len(STIFFNESS) * SAMPLES, dtype=np.float32)


def run_forcectl_float32_into_buffer() -> np.ndarray:
    r = forcectl.sweep(gain=GAINS, stiffness=STIFFNESS, samples=SAMPLES, metrics=False, progress=False, out=BUFFER32)
    assert r.force is not None
    return r.force.reshape(-1, SAMPLES)


def run_forcectl_metrics_only() -> np.ndarray:
    r = forcectl.sweep(gain=GAINS, stiffness=STIFFNESS, samples=SAMPLES, traces=False, progress=False)
    assert r.force is None
    return np.empty(0)


def machine() -> str:
    """Processor model, cores, date and the load average now."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            names = [ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")]
        model = names[0] if names else model
    except OSError:
        pass
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return f"{model}, {os.cpu_count()} cores, {now}"


def load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def run_numpy() -> np.ndarray:
    """All runs at once, tick by tick: the loop of forcectl's step scenario."""
    gain, k_se = grid()
    n = gain.size
    order = len(DEN) - 1
    s = np.zeros((order, n))
    q = np.zeros(n)
    e_prev = np.zeros(n)
    step = MAX_RATE * PERIOD
    gain_xi = gain * XI
    out = np.empty((n, SAMPLES))
    for k in range(SAMPLES):
        y = s[0].copy()
        f = k_se * np.maximum(y, 0.0)
        out[:, k] = f
        e = F_REF - f
        request = q + (gain * e - gain_xi * e_prev)
        hi = np.minimum(q + step, MAX_COMMAND)
        lo = np.maximum(q - step, -MAX_COMMAND)
        q = np.minimum(np.maximum(request, lo), hi)
        e_prev = e
        y = NUM[0] * q + y
        for i in range(order):
            nxt = s[i + 1] if i + 1 < order else 0.0
            s[i] = nxt + NUM[i + 1] * q - DEN[i + 1] * y
    return out


def run_control(count: int) -> np.ndarray:
    import control

    gain, k_se = grid()
    t = np.arange(SAMPLES) * PERIOD
    u = np.full(SAMPLES, F_REF)
    plant = control.tf(NUM, DEN, PERIOD)
    out = np.empty((count, SAMPLES))
    for i in range(count):
        pi = control.tf([gain[i], -gain[i] * XI], [1.0, -1.0], PERIOD)
        loop = control.feedback(pi * plant * k_se[i], 1)
        out[i] = control.forced_response(loop, T=t, U=u).outputs
    return out


def run_dlsim(count: int) -> np.ndarray:
    from scipy import signal

    gain, k_se = grid()
    u = np.full(SAMPLES, F_REF)
    out = np.empty((count, SAMPLES))
    for i in range(count):
        # Closed loop L/(1+L), L = K_se K_f (1 - ξ z⁻¹) N / ((1 - z⁻¹) D).
        ln = k_se[i] * gain[i] * np.convolve([1.0, -XI], NUM)
        ld = np.convolve([1.0, -1.0], DEN)
        _, y = signal.dlsim((ln, ld + ln, PERIOD), u)
        out[i] = y[:, 0]
    return out


def timed(fn: Callable[[], np.ndarray], repeat: int) -> Tuple[float, np.ndarray]:
    times: List[float] = []
    result = np.empty(0)
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs per peer (median reported)")
    ap.add_argument("--subset", type=int, default=500, help="runs for python-control and dlsim")
    ap.add_argument("--full", action="store_true", help="run python-control and dlsim on all 10 000")
    args = ap.parse_args()
    n = GAINS.size * STIFFNESS.size
    subset = n if args.full else min(args.subset, n)

    print(f"machine: {machine()}; load average (1, 5, 15 min) before: {load()}")
    rows = []
    t_fc, ours = timed(lambda: run_forcectl(metrics=False), args.repeat)
    rows.append(("forcectl.sweep (traces)", t_fc, n, False))
    t_fb, into = timed(run_forcectl_into_buffer, args.repeat)
    assert np.array_equal(into, ours)
    rows.append(("forcectl.sweep (traces, into a reused out=)", t_fb, n, False))
    t_32, single = timed(run_forcectl_float32, args.repeat)
    assert np.array_equal(single, ours.astype(np.float32))
    rows.append(("forcectl.sweep (float32 traces)", t_32, n, False))
    t_32b, single = timed(run_forcectl_float32_into_buffer, args.repeat)
    assert np.array_equal(single, ours.astype(np.float32))
    rows.append(("forcectl.sweep (float32 traces, into out=)", t_32b, n, False))
    t_fcm, _ = timed(lambda: run_forcectl(metrics=True), args.repeat)
    rows.append(("forcectl.sweep (traces + metrics)", t_fcm, n, False))
    t_fmo, _ = timed(run_forcectl_metrics_only, args.repeat)
    rows.append(("forcectl.sweep (metrics only)", t_fmo, n, False))
    t_np, batched = timed(run_numpy, max(1, min(args.repeat, 3)))
    rows.append(("batched NumPy", t_np, n, False))
    np.testing.assert_allclose(batched, ours, rtol=1e-12, atol=1e-9)
    t_ct, ctl = timed(lambda: run_control(subset), 1)
    rows.append(("python-control feedback + forced_response", t_ct * n / subset, n, subset < n))
    t_dl, dl = timed(lambda: run_dlsim(subset), 1)
    rows.append(("scipy.signal.dlsim", t_dl * n / subset, n, subset < n))

    # Agreement on the stable runs (the linear peers have no contact or limits).
    stable = np.all(ours[:subset] >= 0.0, axis=1) & np.all(np.isfinite(ctl), axis=1)
    stable &= np.max(np.abs(ctl), axis=1) < 1e6
    never_lost = stable & np.all(np.diff(ours[:subset] > 0, axis=1) >= 0, axis=1)
    dev_ctl = np.max(np.abs(ctl[never_lost] - ours[:subset][never_lost])) if never_lost.any() else float("nan")
    dev_dl = np.max(np.abs(dl[never_lost] - ours[:subset][never_lost])) if never_lost.any() else float("nan")

    print(f"{n} step responses × {SAMPLES} samples (printed G(z), PI of Nemec & Zlajpah 1994 eq. 9, K_f × K_se grid)")
    print(f"{'peer':45s} {'median':>12s} {'× forcectl':>11s}")
    for name, t, _, scaled in rows:
        note = f"  (scaled from {subset} runs)" if scaled else ""
        print(f"{name:45s} {t * 1e3:9.1f} ms {t / t_fc:10.1f}×{note}")
    print(f"batched NumPy equals forcectl (rtol 1e-12); on {int(never_lost.sum())} runs that never lose contact "
          f"python-control differs by at most {dev_ctl:.2e} N, dlsim by {dev_dl:.2e} N")
    print(f"load average (1, 5, 15 min) after: {load()}")


if __name__ == "__main__":
    main()
