"""The core's blocks from Python, against closed-form values."""

import numpy as np
import pytest

import forcectl


def test_incremental_pi_step_response_is_closed_form() -> None:
    # q_d(k) = K_f ((k + 1) - k ξ) for a unit error from rest (Nemec & Zlajpah 1994 eq. 9).
    pi = forcectl.IncrementalPi(0.06, 0.997, max=100.0, max_rate=1e4)
    out = pi.run(np.ones(50))
    k = np.arange(50)
    np.testing.assert_allclose(out, 0.06 * ((k + 1) - k * 0.997), rtol=1e-14)
    assert pi.saturation == ["none"]


def test_incremental_pi_limits_and_per_axis_gains() -> None:
    pi = forcectl.IncrementalPi([0.1, 0.2], 0.0, max=[1.0, 0.25], max_rate=10.0, period=0.01)
    assert pi.axes == 2
    # Rate limit: 10 rad/s × 10 ms = 0.1 per step on both axes.
    np.testing.assert_allclose(pi.step([5.0, 5.0]), [0.1, 0.1])
    assert pi.saturation == ["high", "high"]
    for _ in range(10):
        pi.step([5.0, 5.0])
    np.testing.assert_allclose(pi.output, [1.0, 0.25])


def test_lowpass_step_response_is_closed_form() -> None:
    a, t = 50.0, 0.002
    lp = forcectl.LowPass(a, t)
    big_k = a * t / (2 + a * t)
    p = (2 - a * t) / (2 + a * t)
    k = np.arange(40)
    np.testing.assert_allclose(lp.run(np.ones(40)), 1 - (1 - big_k) * p**k, rtol=1e-13)
    assert lp.coefficients == pytest.approx((big_k, p))


def test_state_variable_filter_gives_the_slope_of_a_ramp() -> None:
    f = forcectl.StateVariableFilter(0.05, 0.01, channels=2)
    k = np.arange(400)
    ramp = np.stack([2.0 * 0.01 * k, -3.0 * 0.01 * k], axis=1)
    out = f.run(ramp)
    assert out.shape == (400, 2)
    np.testing.assert_allclose(out[-1], [2.0, -3.0], rtol=1e-9)


def test_stiffness_estimator_finds_the_spring_and_the_gain_follows() -> None:
    est = forcectl.StiffnessEstimator(100.0, 0.01)
    k = np.arange(200)
    x = 0.1 + 0.05 * np.sin(0.1 * k)
    estimates = est.run(350.0 * x, x)
    assert estimates.shape == (200,)
    assert estimates[-1] == pytest.approx(350.0, abs=1e-3)
    assert est.has_data == [True]
    gain = forcectl.AdaptiveGain(21.0, 0.001, 0.1, 0.06)
    assert gain.step(est.estimate)[0] == pytest.approx(21.0 / 350.0, rel=1e-5)
    assert gain.step([1400.0])[0] == pytest.approx(0.015)
    assert gain.step([1400.0], has_data=False)[0] == 0.06


def test_outer_pi_law_matches_perez_ubeda2020_table1() -> None:
    law = forcectl.OuterLaw(kp=0.001, ki=0.0001, max=0.05, max_rate=10.0, period=0.002)
    u = law.step(5.0, 3.0)
    assert u[0] == pytest.approx(0.001 * 2.0 + 0.0001 * 0.002 * 2.0, rel=1e-14)
    law.set_gains(kp=0.002)
    assert law.gains["kp"][0] == 0.002 and law.gains["ki"][0] == 0.0001
    series = forcectl.OuterLaw(kp=0.01, period=0.01).run(5.0, np.zeros(3))
    np.testing.assert_allclose(series, [0.05, 0.05, 0.05])


def test_joint_plant_tracks_its_command() -> None:
    j = forcectl.JointPlant(step=1e-4)
    j.command(1e-3)
    for _ in range(20_000):
        j.step()
    assert j.position == pytest.approx(1e-3, abs=1e-9)  # G1(0) = 1
    assert forcectl.riko106_joint_params()["k_p"] == 1400.0


def test_step_metrics_of_a_first_order_response() -> None:
    t = np.arange(5001) * 1e-3
    y = 1 - np.exp(-t / 0.5)
    m = forcectl.step_metrics(t, y, target=1.0)
    assert m["rise_time"] == pytest.approx(0.5 * np.log(9), abs=1e-6)
    assert m["overshoot_pct"] == 0.0
    assert forcectl.contact_losses([False, True, True, False, True, False]) == 2
