"""Sweeps: 10 000 runs complete and agree with single runs; Ctrl-C and
callback exceptions stop them promptly."""

import _thread
import threading
import time

import numpy as np
import pytest

import forcectl

GAINS = np.linspace(0.01, 0.2, 100)
STIFFNESS = np.linspace(100.0, 1000.0, 100)


def test_ten_thousand_step_responses_agree_with_single_runs() -> None:
    calls = []
    r = forcectl.sweep(
        gain=GAINS, stiffness=STIFFNESS, samples=1000, progress=False, callback=lambda d, n: calls.append((d, n))
    )
    assert r.shape == (100, 100) and r.runs == 10_000
    assert r.force is not None and r.force.shape == (100, 100, 1000)
    assert calls[-1] == (10_000, 10_000)
    assert r.metrics is not None and r.metrics.overshoot_pct.shape == (100, 100)
    # Every 97th run (indices spread over the grid, incl. unstable loops).
    for flat in range(0, 10_000, 97):
        i, j = divmod(flat, 100)
        single = forcectl.step_response(gain=GAINS[i], stiffness=STIFFNESS[j], duration=10.0)
        np.testing.assert_array_equal(r.force[i, j], single.force)
        assert r.metrics.contact_losses[i, j] == single.metrics["contact_losses"]
        np.testing.assert_array_equal(r.metrics.overshoot_pct[i, j], single.metrics["overshoot_pct"])
    # The stiffest, highest-gain corner is unstable (K_f K_se far above the
    # critical 0.2244 × 350): it bounces off the surface.
    assert r.metrics.contact_losses[-1, -1] > 0
    assert r.metrics.contact_losses[0, 0] == 0


def test_a_sweep_into_out_reuses_the_buffer_and_equals_a_fresh_one() -> None:
    fresh = forcectl.sweep(gain=GAINS[::10], stiffness=STIFFNESS[::10], samples=300, progress=False)
    assert fresh.force is not None
    buf = np.full(100 * 300, np.nan)
    again = forcectl.sweep(gain=GAINS[::10], stiffness=STIFFNESS[::10], samples=300, progress=False, out=buf)
    assert again.force is not None and again.force.shape == (10, 10, 300)
    assert np.shares_memory(again.force, buf)
    np.testing.assert_array_equal(again.force, fresh.force)
    np.testing.assert_array_equal(buf.reshape(10, 10, 300), fresh.force)
    # A second sweep into the same buffer overwrites every sample.
    other = forcectl.sweep(gain=GAINS[::10] * 0.5, stiffness=STIFFNESS[::10], samples=300, progress=False, out=buf)
    assert other.force is not None and np.shares_memory(other.force, buf)
    single = forcectl.step_response(gain=GAINS[90] * 0.5, stiffness=STIFFNESS[90], duration=3.0)
    np.testing.assert_array_equal(buf.reshape(10, 10, 300)[9, 9], single.force)


def test_out_of_the_wrong_kind_is_refused_and_left_alone() -> None:
    kw = dict(gain=GAINS[:4], stiffness=STIFFNESS[:5], samples=100, progress=False)
    with pytest.raises(TypeError, match="float64 or float32 ndarray, got float16"):
        forcectl.sweep(**kw, out=np.zeros(2000, dtype=np.float16))
    with pytest.raises(ValueError, match="`dtype` is float32 but `out` is float64"):
        forcectl.sweep(**kw, out=np.zeros(2000), dtype=np.float32)
    with pytest.raises(ValueError, match="`dtype` is int64, must be float64 or float32"):
        forcectl.sweep(**kw, dtype=np.int64)
    with pytest.raises(TypeError, match="out"):
        forcectl.sweep(**kw, out=[0.0] * 2000)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="must be 20 runs"):
        forcectl.sweep(**kw, out=np.zeros(2001))
    with pytest.raises(ValueError, match=r"shape \[20, 50\], must be \(20, 100\)"):
        forcectl.sweep(**kw, out=np.zeros(1000))
    strided = np.zeros(4000)[::2]
    with pytest.raises(ValueError, match="C-contiguous"):
        forcectl.sweep(**kw, out=strided)
    frozen = np.zeros(2000)
    frozen.flags.writeable = False
    with pytest.raises(ValueError, match="out"):
        forcectl.sweep(**kw, out=frozen)
    with pytest.raises(ValueError, match="traces=False"):
        forcectl.sweep(**kw, traces=False, out=np.zeros(2000))
    assert not frozen.any() and not strided.any()


def test_float32_traces_are_the_float64_ones_rounded_with_the_same_metrics() -> None:
    kw = dict(gain=GAINS[::10], stiffness=STIFFNESS[::10], samples=300, progress=False)
    double = forcectl.sweep(**kw)
    single = forcectl.sweep(**kw, dtype=np.float32)
    assert double.force is not None and single.force is not None
    assert single.force.dtype == np.float32 and single.force.shape == (10, 10, 300)
    np.testing.assert_array_equal(single.force, double.force.astype(np.float32))
    assert not np.array_equal(single.force.astype(np.float64), double.force)  # rounding did happen
    assert double.metrics is not None and single.metrics is not None
    for name in double.metrics:
        np.testing.assert_array_equal(single.metrics[name], double.metrics[name])
    # Into a float32 buffer: its dtype is the traces' without asking.
    buf = np.full(100 * 300, np.nan, dtype=np.float32)
    again = forcectl.sweep(**kw, out=buf)
    assert again.force is not None and np.shares_memory(again.force, buf)
    np.testing.assert_array_equal(buf.reshape(10, 10, 300), single.force)
    # The joint plant, run one by one.
    joint = dict(plant=forcectl.SplitJoint(), gain=[1e-4, 1e-3], duration=0.1, progress=False)
    d, s = forcectl.sweep(**joint), forcectl.sweep(**joint, dtype=np.float32)
    assert d.force is not None and s.force is not None
    np.testing.assert_array_equal(s.force, d.force.astype(np.float32))


def test_paired_sweep_without_grid_and_the_table() -> None:
    r = forcectl.sweep(gain=[0.02, 0.06], stiffness=[350.0, 700.0], grid=False, duration=1.0, progress=False)
    assert r.shape == (2,)
    single = forcectl.step_response(gain=0.06, stiffness=700.0, duration=1.0)
    np.testing.assert_array_equal(r.force[1], single.force)
    df = r.to_pandas()
    assert list(df["stiffness"]) == [350.0, 700.0] and "settling_time" in df


def test_joint_plant_sweep_matches_single_runs() -> None:
    joint = forcectl.SplitJoint()
    r = forcectl.sweep(joint, gain=[1e-4, 1e-3], duration=0.2, progress=False)
    single = forcectl.step_response(joint, gain=1e-3, duration=0.2)
    np.testing.assert_array_equal(r.force[1], single.force)


def _long_sweep(**kw):  # type: ignore[no-untyped-def]
    # 20 000 runs of 200 s: far longer than the tests wait for.
    return forcectl.sweep(
        gain=np.linspace(0.01, 0.2, 200), stiffness=np.linspace(100, 1000, 100), duration=200.0,
        traces=False, metrics=False, progress=False, interval=0.01, **kw
    )


def test_an_exception_from_the_callback_cancels_the_sweep() -> None:
    class Stop(Exception):
        pass

    seen = []

    def callback(done: int, total: int) -> None:
        seen.append(done)
        if len(seen) == 3:
            raise Stop(done)

    with pytest.raises(Stop):
        _long_sweep(callback=callback)
    assert len(seen) == 3 and seen[-1] < 20_000


def test_keyboard_interrupt_during_a_sweep_returns_promptly() -> None:
    # SIGINT as Ctrl-C delivers it, from a timer thread, 0.2 s into the sweep.
    timer = threading.Timer(0.2, _thread.interrupt_main)
    start = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            _long_sweep()
    finally:
        timer.cancel()
    # Generous: the point is that it returns at all, long before the sweep would end.
    assert time.perf_counter() - start < 60.0
    # The module still works afterwards.
    assert forcectl.sweep(gain=[0.06], duration=0.1, progress=False).runs == 1


def test_progress_bar_writes_to_stderr(capsys: pytest.CaptureFixture[str]) -> None:
    forcectl.sweep(gain=GAINS[:5], duration=0.1, progress=True)
    err = capsys.readouterr().err
    assert "5/5 runs" in err
