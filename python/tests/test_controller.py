"""The composed main tick from Python: closed-form first commands, the hybrid
combination, a held command on a sensor fault, the adaptive gain finding
the contact stiffness, step and run agreeing, and the refused arguments."""

import math
from typing import Callable

import numpy as np
import pytest

import forcectl

K_SPRING = 350.0  # N/rad, the contact of the examples below


def joint_controller(**kw: object) -> forcectl.ForceController:
    # Rate and speed limits (100 rad/s: 1 rad per tick) that these tests never reach.
    pi = forcectl.IncrementalPi(0.002, 0.5, max=1.0, max_rate=100.0, period=0.01)
    return forcectl.ForceController(pi, range=200.0, max_speed=100.0, max_deviation=0.1, max_force=150.0, **kw)


def press(ctl: forcectl.ForceController, ticks: int, stiffness: float, force_ref: "float | Callable[[int], float]") -> float:
    """A joint pressing on a spring at q = 0 behind an ideal position loop
    that reaches the command one tick later; returns the last position."""
    q = 0.0
    for k in range(ticks):
        f = stiffness * max(q, 0.0)
        ref = force_ref(k) if callable(force_ref) else force_ref
        q = float(ctl.step(f, ref, position=q)[0])
    return q


def test_first_commands_are_the_incremental_pi_of_eq_9() -> None:
    # e(0) = 10 N with nothing sensed: q_d(0) = K_f e(0) = 0.02 rad; then the
    # spring reads 350 x 0.02 = 7 N, e(1) = 3 N: q_d(1) = 0.02 + K_f (3 - 0.5 x 10).
    ctl = joint_controller()
    assert ctl.step(0.0, 10.0)[0] == pytest.approx(0.02, abs=1e-15)
    assert ctl.fault is None and ctl.contact == [False]
    assert ctl.step(K_SPRING * 0.02, 10.0)[0] == pytest.approx(0.02 + 0.002 * (3.0 - 0.5 * 10.0), abs=1e-15)
    assert ctl.contact == [True] and ctl.force[0] == pytest.approx(7.0, abs=1e-12)


def test_the_force_loop_settles_on_the_reference() -> None:
    q = press(joint_controller(), 300, K_SPRING, 10.0)
    assert abs(K_SPRING * q - 10.0) < 1e-6


def test_a_position_axis_follows_the_path_and_a_force_axis_the_law() -> None:
    # Nemec & Zlajpah 1994 eq. 1: y_d = S x_f + (I - S) x_p, axis 0 force controlled on
    # channel 1, axis 1 on the path.
    pi = forcectl.IncrementalPi([0.002, 0.002], 0.5, max=1.0, max_rate=100.0, period=0.01)
    ctl = forcectl.ForceController(pi, range=200.0, max_speed=100.0, max_deviation=0.1, selection=[1, 0])
    cmd = ctl.step([0.0, 55.0], [10.0, 10.0], path=[0.3, 0.25], position=[0.3, 0.25])
    assert cmd[0] == pytest.approx(0.02, abs=1e-15)
    assert cmd[1] == 0.25
    assert ctl.selection == [1, 0] and ctl.force[1] == 0.0


def test_a_faulted_sample_holds_the_command_and_says_why() -> None:
    ctl = joint_controller()
    first = ctl.step(0.0, 10.0).copy()
    held = ctl.step(math.nan, 10.0)
    assert np.array_equal(held, first)
    assert ctl.fault is not None and ctl.fault.startswith("sensor:")
    ctl.step(250.0, 10.0)  # beyond the 200 N range
    assert ctl.fault is not None and "range" in ctl.fault
    ctl.step(0.0, 10.0)
    assert ctl.fault is None


def test_step_and_run_give_the_same_ticks() -> None:
    rng = np.random.default_rng(3)
    raw = rng.uniform(0.0, 20.0, 200)
    ref = 10.0 + rng.uniform(-1.0, 1.0, 200)
    one, many = joint_controller(), joint_controller()
    stepped = np.array([one.step(r, f)[0] for r, f in zip(raw, ref)])
    frame = many.run(raw, ref)
    assert np.array_equal(frame.command, stepped)
    assert frame.contact.dtype == bool and frame.contact.tolist() == list(raw > 1.0)
    assert all(f is None for f in frame.fault)
    assert np.array_equal(many.command, one.command)


def test_the_adaptive_gain_finds_the_contact_stiffness() -> None:
    # Designed for 350 N/rad (loop gain K_0 = 0.002 x 350 = 0.7), pressing on
    # 175 N/rad: the estimator finds the stiffness from the filtered
    # derivatives and the law runs at K_f = K_0 / 175, the design loop gain.
    est = forcectl.StiffnessEstimator(350.0, 1e-4)
    gain = forcectl.AdaptiveGain(0.7, 1e-5, 0.01, 0.002)
    ctl = joint_controller(estimator=est, gain=gain)
    assert ctl.loop_gain[0] == 0.002
    press(ctl, 600, 175.0, lambda k: 10.0 + 4.0 * math.sin(0.05 * k))
    assert ctl.estimate is not None
    assert ctl.estimate[0] == pytest.approx(175.0, rel=1e-3)
    assert ctl.loop_gain[0] == pytest.approx(0.7 / 175.0, rel=1e-3)
    assert joint_controller().estimate is None


def test_engage_continues_from_the_robot_command() -> None:
    ctl = joint_controller()
    ctl.engage(0.4, K_SPRING * 0.4, 10.0)
    assert ctl.command[0] == 0.4
    # Eq. 9 from the engaged state: q_d = 0.4 + K_f (e - xi e_prev), e_prev = 10 - 140.
    e_prev, e = 10.0 - 140.0, 10.0 - 139.0
    assert ctl.step(139.0, 10.0)[0] == pytest.approx(0.4 + 0.002 * (e - 0.5 * e_prev), abs=1e-14)


def test_refused_arguments() -> None:
    with pytest.raises(forcectl.ConfigError, match=r"Conditioner: `range\[0\]` = -1 must be > 0") as e:
        joint_controller_with(range=-1.0)
    assert e.value.field == "range"
    with pytest.raises(forcectl.ConfigError, match=r"Guard: `max_speed\[0\]` = 0 must be > 0"):
        joint_controller_with(max_speed=0.0)
    with pytest.raises(forcectl.ConfigError, match=r"Selection"):
        joint_controller_with(selection=[7])
    with pytest.raises(forcectl.ConfigError, match=r"`selection.size` = 2 must be 1"):
        joint_controller_with(selection=[1, 0])
    with pytest.raises(TypeError, match="must be an IncrementalPi or an OuterLaw, not float"):
        forcectl.ForceController(0.5, range=1.0, max_speed=1.0, max_deviation=1.0)  # type: ignore[arg-type]
    est = forcectl.StiffnessEstimator(350.0, 1e-4)
    with pytest.raises(TypeError, match="both `estimator` and `gain`"):
        joint_controller_with(estimator=est)
    gain2 = forcectl.AdaptiveGain([0.7, 0.7], 1e-5, 0.01, 0.002)
    with pytest.raises(forcectl.ConfigError, match=r"`gain.axes` = 2 must be 1, as the law's"):
        joint_controller_with(estimator=est, gain=gain2)
    with pytest.raises(TypeError):
        joint_controller_with(gains=1.0)
    ctl = joint_controller()
    with pytest.raises(forcectl.ConfigError, match=r"`raw` = 2 must have 1 or 1 entries"):
        ctl.step([1.0, 2.0], 10.0)


def joint_controller_with(**kw: object) -> forcectl.ForceController:
    args: dict = {"range": 200.0, "max_speed": 1.0, "max_deviation": 0.1}
    args.update(kw)
    return forcectl.ForceController(forcectl.IncrementalPi(0.002, 0.5), **args)
