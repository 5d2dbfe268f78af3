"""Pickling of the objects a user sends to Dask workers (plants and force
laws): the copy, made again by the constructor from the Rust block's own
fields, gives the original's results bit for bit."""

from __future__ import annotations

import copy
import pickle
from typing import TypeVar, cast

import numpy as np
import pytest

import forcectl

PROTOCOLS = [0, 2, pickle.HIGHEST_PROTOCOL]

T = TypeVar("T")


def roundtrip(obj: T, protocol: int) -> T:
    return cast(T, pickle.loads(pickle.dumps(obj, protocol=protocol)))


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_an_incremental_pi_copy_continues_mid_run_bit_for_bit(protocol: int) -> None:
    pi = forcectl.IncrementalPi([0.06, 0.002], [0.997, 0.5], max=[0.5, 0.01], max_rate=[10.0, 0.2], period=0.01)
    rng = np.random.default_rng(7)
    errors = rng.normal(0.0, 20.0, size=(200, 2))
    pi.run(errors[:100])
    pi.set_gain([0.05, 0.003])
    twin = roundtrip(pi, protocol)
    assert isinstance(twin, forcectl.IncrementalPi)
    assert twin.output.tobytes() == pi.output.tobytes()
    assert twin.last_error.tobytes() == pi.last_error.tobytes()
    assert twin.gain.tobytes() == pi.gain.tobytes() and twin.xi.tobytes() == pi.xi.tobytes()
    assert twin.period == pi.period and twin.axes == 2
    # The second axis saturates on rate and magnitude on the way: the limits came along.
    rest = pi.run(errors[100:])
    assert twin.run(errors[100:]).tobytes() == rest.tobytes()
    assert np.max(np.abs(rest[:, 1])) == 0.01


def test_an_incremental_pi_copy_from_rest_gives_the_closed_form_step() -> None:
    # From rest, a unit error gives q_d(k) = K_f ((k + 1) - k ξ).
    twin = copy.deepcopy(forcectl.IncrementalPi(0.06, 0.997, max=100.0, max_rate=1e6))
    k = np.arange(50)
    np.testing.assert_allclose(twin.run(np.ones(50)), 0.06 * ((k + 1) - k * 0.997), rtol=1e-12)


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_an_outer_law_at_rest_pickles_with_its_configuration(protocol: int) -> None:
    law = forcectl.OuterLaw(
        kp=[0.001, 0.002],
        kd=[1e-5, 0.0],
        ki=[0.0001, 0.01],
        kv=[0.1, 0.0],
        kff=[0.0, 1e-4],
        max=[0.05, 0.02],
        max_rate=[10.0, 0.5],
        period=0.002,
        integral_max=[0.01, 0.004],
        transfer_time_constant=0.05,
    )
    law.set_gains(kp=[0.0015, 0.002])
    twin = roundtrip(law, protocol)
    assert isinstance(twin, forcectl.OuterLaw)
    for name, value in law.gains.items():
        assert twin.gains[name].tobytes() == value.tobytes(), name
    rng = np.random.default_rng(3)
    force = 5.0 + rng.normal(0.0, 2.0, size=(500, 2))
    velocity = rng.normal(0.0, 0.01, size=(500, 2))
    a = law.run(8.0, force, velocity)
    b = twin.run(8.0, force, velocity)
    assert a.tobytes() == b.tobytes()
    # The integral bound came along: the second axis's integral term holds at 0.004.
    assert twin.integral.tobytes() == law.integral.tobytes()
    assert law.integral[1] == pytest.approx(0.004, rel=1e-12)
    # The changed gain is the one pickled: a copy of a law with the original gain differs.
    law.reset()
    law.set_gains(kp=[0.001, 0.002])
    assert law.run(8.0, force, velocity).tobytes() != a.tobytes()


def test_a_stepped_outer_law_refuses_to_pickle_until_reset() -> None:
    law = forcectl.OuterLaw(kp=0.001, ki=0.0001, max=0.05)
    law.step(5.0, 3.0)
    with pytest.raises(TypeError, match="stepped"):
        pickle.dumps(law)
    law.engage(0.01, 5.0, 3.0)
    with pytest.raises(TypeError, match="stepped"):
        copy.deepcopy(law)
    law.reset()
    twin = copy.deepcopy(law)
    # Pérez-Ubeda et al. 2020 PI from rest: u = K_p e + K_i T e.
    assert twin.step(5.0, 3.0)[0] == pytest.approx(0.001 * 2.0 + 0.0001 * 0.002 * 2.0, rel=1e-15)
    assert law.step(5.0, 3.0).tobytes() == np.array([twin.output[0]]).tobytes()


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_a_split_joint_copy_runs_the_step_bit_for_bit(protocol: int) -> None:
    joint = forcectl.SplitJoint(
        params={"k_p": 30.0, "n": 120.0},
        plant_step=2e-4,
        main_period=0.008,
        axis_period=0.0016,
        exchange_delay=2,
        antialias_pole=40.0,
    )
    twin = roundtrip(joint, protocol)
    assert isinstance(twin, forcectl.SplitJoint)
    assert repr(twin) == repr(joint)
    assert twin.params == joint.params and twin.params["k_p"] == 30.0
    assert twin.main_period == 0.008
    a = forcectl.step_response(joint, duration=1.0)
    b = forcectl.step_response(twin, duration=1.0)
    for name in a.fields:
        assert a[name].tobytes() == b[name].tobytes(), name
    # A copy that lost the overrides would differ from it.
    default = forcectl.step_response(forcectl.SplitJoint(), duration=1.0)
    assert default.force.tobytes() != a.force.tobytes()


def test_an_unpickled_law_is_checked_again_by_the_rust_block() -> None:
    # The pickle holds the constructor's arguments: a corrupted gain is refused on loading.
    data = pickle.dumps(forcectl.IncrementalPi(0.25), protocol=0)
    assert data.count(b"0.25") == 1
    with pytest.raises(forcectl.ConfigError, match="gain"):
        pickle.loads(data.replace(b"0.25", b"-0.25"))


def joint_drive(joint: forcectl.JointPlant, f_ext: float) -> np.ndarray:
    """600 fine steps against a steady load, commanded every 8 steps."""
    rows = []
    for k in range(600):
        if k % 8 == 0:
            joint.command(0.02, 0.1)
        joint.step(f_ext)
        rows.append(joint.state)
    return np.array(rows)


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_a_joint_plant_reset_under_load_pickles_and_steps_bit_for_bit(protocol: int) -> None:
    joint = forcectl.JointPlant(step=2e-4, position_loop="sampled", params={"k_p": 30.0, "n": 120.0})
    joint.reset(0.01, -5.0)
    twin = roundtrip(joint, protocol)
    assert isinstance(twin, forcectl.JointPlant)
    assert twin.params == joint.params and twin.params["n"] == 120.0
    assert np.array(twin.state).tobytes() == np.array(joint.state).tobytes()
    # At rest under the load: ω = 0 and the integrator holds it, z = −n R f_ext / (K_i K_vi).
    p = twin.params
    assert twin.state[1] == 0.0
    assert twin.state[2] == pytest.approx(-120.0 * p["r"] * -5.0 / (p["k_i"] * p["k_vi"]), rel=1e-15)
    a = joint_drive(joint, -5.0)
    assert joint_drive(twin, -5.0).tobytes() == a.tobytes()
    # The step and the sampled loop came along: the default plant from the same reset differs.
    other = forcectl.JointPlant(params={"k_p": 30.0, "n": 120.0})
    other.reset(0.01, -5.0)
    assert joint_drive(other, -5.0).tobytes() != a.tobytes()


def test_a_commanded_joint_plant_refuses_to_pickle_until_reset() -> None:
    joint = forcectl.JointPlant()
    fresh = copy.deepcopy(joint)
    assert fresh.state == (0.0, 0.0, 0.0)
    joint.command(0.01)
    with pytest.raises(TypeError, match="JointPlant.*stepped.*reset"):
        pickle.dumps(joint)
    joint.reset(0.005)
    assert copy.deepcopy(joint).position == 0.005


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_an_elastic_arm_on_a_plate_pickles_with_its_state(protocol: int) -> None:
    z = forcectl.ElasticArm().tcp_pose[2, 3]
    arm = forcectl.ElasticArm(step=1e-4, surface_z=z - 0.005 + 1e-4, material="aluminium")
    # The plate came along: the ball 0.1 mm into aluminium (5e6 N/m) pushes with 500 N.
    np.testing.assert_allclose(roundtrip(arm, protocol).contact_wrench, np.array([0, 0, 500.0, 0, 0, 0]), atol=1e-6)
    q = arm.link_position
    arm.set_state(q + 1e-5, q + 2e-5, qdot=np.full(6, 1e-3), thetadot=np.full(6, -1e-3))
    twin = roundtrip(arm, protocol)
    assert isinstance(twin, forcectl.ElasticArm)
    names = ("link_position", "motor_position", "link_velocity", "motor_velocity", "contact_wrench")
    for name in names:
        assert getattr(twin, name).tobytes() == getattr(arm, name).tobytes(), name
    assert twin.step_size == 1e-4 and twin.time == 0.0
    tau = np.array([0.5, -2.0, 1.0, 0.2, 0.0, -0.1])
    arm.step(tau, steps=300)
    twin.step(tau, steps=300)
    for name in names:
        assert getattr(twin, name).tobytes() == getattr(arm, name).tobytes(), name
    assert twin.time == arm.time == pytest.approx(0.03, rel=1e-12)


def test_an_elastic_arm_from_files_pickles_and_a_stepped_one_refuses() -> None:
    import pathlib

    models = pathlib.Path(__file__).resolve().parents[2] / "models"
    arm = forcectl.ElasticArm(models / "ur3.urdf", models / "ur3.toml", q=[0.1, -1.2, 1.7, -2.0, -1.5, 1.6])
    twin = copy.deepcopy(arm)
    assert twin.link_inertia.tobytes() == arm.link_inertia.tobytes()
    assert twin.tcp_pose.tobytes() == arm.tcp_pose.tobytes()
    arm.step(steps=1)
    with pytest.raises(TypeError, match="ElasticArm.*stepped.*rest_at"):
        pickle.dumps(arm)
    arm.rest_at(arm.link_position)
    assert copy.deepcopy(arm).link_position.tobytes() == arm.link_position.tobytes()


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_a_low_pass_reset_to_a_value_pickles_and_filters_bit_for_bit(protocol: int) -> None:
    lp = forcectl.LowPass(40.0, 0.002, channels=3)
    lp.reset([1.0, -2.0, 0.5])
    twin = roundtrip(lp, protocol)
    assert isinstance(twin, forcectl.LowPass)
    assert twin.channels == 3 and twin.coefficients == lp.coefficients
    assert twin.output.tobytes() == lp.output.tobytes()
    # From steady state at v, a step to u: y(k) = u - (1 - K)(u - v) p^k, K = aT/(2 + aT), p = (2 - aT)/(2 + aT).
    at = 40.0 * 0.002
    gain, pole = at / (2 + at), (2 - at) / (2 + at)
    u, v = np.array([3.0, 0.0, 0.5]), np.array([1.0, -2.0, 0.5])
    k = np.arange(100)[:, None]
    y = twin.run(np.tile(u, (100, 1)))
    np.testing.assert_allclose(y, u - (1 - gain) * (u - v) * pole**k, rtol=1e-12, atol=1e-15)
    assert lp.run(np.tile(u, (100, 1))).tobytes() == y.tobytes()


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_a_state_variable_filter_at_rest_pickles_and_differentiates_bit_for_bit(protocol: int) -> None:
    svf = forcectl.StateVariableFilter(0.03, 0.004, channels=2)
    twin = roundtrip(svf, protocol)
    assert twin.coefficients == svf.coefficients and twin.channels == 2
    svf.reset([2.0, -1.0])
    twin = roundtrip(svf, protocol)
    # At rest on v, a step to u: y(k) = g (u - v) p^k, g = 2/(T + 2b), p = (2b - T)/(2b + T).
    g, p = 2 / (0.004 + 0.06), (0.06 - 0.004) / (0.06 + 0.004)
    u, v = np.array([5.0, -1.0]), np.array([2.0, -1.0])
    y = twin.run(np.tile(u, (80, 1)))
    np.testing.assert_allclose(y, g * (u - v) * p ** np.arange(80)[:, None], rtol=1e-12, atol=1e-300)
    assert svf.run(np.tile(u, (80, 1))).tobytes() == y.tobytes()


def test_a_stepped_filter_refuses_to_pickle_until_reset() -> None:
    for f in (forcectl.LowPass(), forcectl.StateVariableFilter()):
        f.step(1.0)
        with pytest.raises(TypeError, match="stepped.*reset"):
            pickle.dumps(f)
        with pytest.raises(TypeError, match="stepped"):
            copy.deepcopy(f)
        f.reset(0.25)
        assert copy.deepcopy(f).step(0.25)[0] == pytest.approx(0.25 if isinstance(f, forcectl.LowPass) else 0.0, abs=1e-15)


def press_estimates(est: forcectl.StiffnessEstimator) -> np.ndarray:
    """A joint pressing a 500 N/rad spring along a sine: the estimates."""
    k = np.arange(400)
    x = 0.01 + 0.005 * np.sin(0.07 * k)
    contact = k >= 20
    return est.run(500.0 * x, x, in_contact=contact)


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_a_stiffness_estimator_pickles_with_its_configuration_and_arming(protocol: int) -> None:
    est = forcectl.StiffnessEstimator(
        350.0,
        1e-4,
        period=0.008,
        filter_time_constant=0.04,
        forgetting=0.6,
        sigma0=2.0,
        initial_estimate=300.0,
        estimate_min=50.0,
        estimate_max=5000.0,
        initial_covariance=1e3,
        covariance_min=1e-6,
        covariance_max=1e6,
        min_updates=5,
        armed=False,
    )
    est.arm()
    twin = roundtrip(est, protocol)
    assert isinstance(twin, forcectl.StiffnessEstimator)
    assert twin.armed and twin.estimate[0] == 300.0 and twin.covariance[0] == 1e3
    # Variable forgetting starts at λ = 1.
    assert twin.forgetting_factor[0] == 1.0
    a = press_estimates(est)
    b = press_estimates(twin)
    assert a.tobytes() == b.tobytes()
    assert twin.covariance.tobytes() == est.covariance.tobytes()
    assert twin.update_count == est.update_count and twin.update_count[0] > 300
    assert b[-1] == pytest.approx(500.0, rel=1e-3)  # from 300: the spring of 500 N/rad
    # A reset estimator pickles again, arming kept; a stepped one refuses.
    with pytest.raises(TypeError, match="StiffnessEstimator.*stepped"):
        pickle.dumps(est, protocol=protocol)
    est.reset()
    again = roundtrip(est, protocol)
    assert again.armed and press_estimates(again).tobytes() == a.tobytes()


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_an_adaptive_gain_pickles_with_its_configuration(protocol: int) -> None:
    gain = forcectl.AdaptiveGain([21.0, 3.0], [0.001, 0.002], [0.1, 0.01], [0.06, 0.005])
    twin = roundtrip(gain, protocol)
    assert isinstance(twin, forcectl.AdaptiveGain)
    assert twin.gain.tobytes() == gain.gain.tobytes() and twin.axes == 2
    estimates = np.array([[350.0, 600.0], [1400.0, 100.0], [1e5, 1e5]])
    has_data = np.array([[False, True], [True, True], [True, True]])
    out = twin.run(estimates, has_data)
    # K_f = clamp(K_0 / K̂, gain_min, gain_max), the initial gain without data.
    np.testing.assert_allclose(out, [[0.06, 0.005], [0.015, 0.01], [0.001, 0.002]], rtol=1e-15)
    assert gain.run(estimates, has_data).tobytes() == out.tobytes()
    assert twin.saturated == gain.saturated == [True, True]
    with pytest.raises(TypeError, match="AdaptiveGain.*stepped"):
        pickle.dumps(gain)
    gain.reset()
    assert roundtrip(gain, protocol).gain.tobytes() == np.array([0.06, 0.005]).tobytes()


def phase_profile() -> tuple[list[float], list[str | None]]:
    force = [0.0] * 5 + [0.5 * k for k in range(40)] + [20.0] * 30 + [0.1] * 10 + [0.0] * 5
    commands: list[str | None] = [None] * len(force)
    commands[2] = "approach"
    commands[70] = "depart"
    return force, commands


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_a_phase_machine_pickles_with_its_configuration(protocol: int) -> None:
    machine = forcectl.PhaseMachine(
        0.008,
        0.02,
        0.01,
        contact_threshold=2.0,
        loss_threshold=1.0,
        loss_ticks=4,
        reach_band=0.5,
        impact_gain_scale=0.25,
        reapproach_speed=0.005,
        depart_speed=0.03,
    )
    twin = roundtrip(machine, protocol)
    assert isinstance(twin, forcectl.PhaseMachine)
    # A depart of d = 10 mm at 30 mm/s and T = 8 ms: ⌈d / (v T)⌉ = ⌈41.67⌉ = 42 ticks.
    assert twin.depart_ticks == machine.depart_ticks == 42
    force, commands = phase_profile()
    a = machine.run(force, 15.0, commands)
    b = twin.run(force, 15.0, commands)
    assert list(a["phase"]) == list(b["phase"])
    assert "impact" in list(a["phase"]) and "depart" in list(a["phase"])
    for name in ("gain_scale", "velocity", "path_may_advance"):
        assert np.asarray(a[name]).tobytes() == np.asarray(b[name]).tobytes(), name
    # The impact gain scale came along.
    assert 0.25 in set(np.asarray(b["gain_scale"]).tolist())
    with pytest.raises(TypeError, match="PhaseMachine.*stepped"):
        pickle.dumps(machine)


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_a_force_loop_pickles_with_its_plant(protocol: int) -> None:
    loop = forcectl.ForceLoop(forcectl.TfPlant.riko106().delayed(1), stiffness=500.0, xi=0.99)
    twin = roundtrip(loop, protocol)
    assert isinstance(twin, forcectl.ForceLoop)
    assert twin.stiffness == 500.0 and twin.xi == 0.99 and twin.period == loop.period
    gains = np.linspace(0.001, 0.1, 50)
    assert twin.root_locus(gains).tobytes() == loop.root_locus(gains).tobytes()
    assert twin.characteristic(0.03).tobytes() == loop.characteristic(0.03).tobytes()
    assert twin.critical_gain() == loop.critical_gain()
    # On the critical gain a pole sits on the unit circle.
    assert np.max(np.abs(twin.poles(twin.critical_gain()))) == pytest.approx(1.0, abs=1e-6)
    # The delay came along: the printed plant's loop has another critical gain.
    assert forcectl.ForceLoop(stiffness=500.0, xi=0.99).critical_gain() != twin.critical_gain()


def controller_run(ctl: forcectl.ForceController) -> list[bytes]:
    """Two axes pressing springs of 400 and 900 N/rad behind an ideal position loop."""
    q = np.zeros(2)
    out = []
    for k in range(300):
        cmd = ctl.step(np.array([400.0, 900.0]) * q + 0.3 * np.sin(k), [10.0, 20.0], position=q, velocity=q * 0.1)
        q = cmd
        out.append(cmd.tobytes() + ctl.force.tobytes() + bytes(ctl.contact))
    return out


@pytest.mark.parametrize("protocol", PROTOCOLS)
def test_an_adaptive_force_controller_pickles_with_what_it_was_built_from(protocol: int) -> None:
    for law in (
        forcectl.IncrementalPi([0.002, 0.001], [0.5, 0.6], max=0.5, max_rate=2.0, period=0.008),
        forcectl.OuterLaw(kp=[0.002, 0.001], kd=[1e-5, 2e-5], ki=[0.01, 0.02], max=0.5, max_rate=2.0, period=0.008),
    ):
        if isinstance(law, forcectl.IncrementalPi):
            law.step([3.0, -2.0])  # the law's state came along with it
        ctl = forcectl.ForceController(
            law,
            range=200.0,
            saturation=[150.0, 180.0],
            deadband=[0.1, 0.2],
            bias=[0.5, -0.5],
            stuck_samples=50,
            max_speed=[1.0, 0.5],
            max_deviation=0.1,
            max_force=[160.0, 170.0],
            contact_threshold=[1.0, 2.0],
            estimator=forcectl.StiffnessEstimator([350.0, 700.0], 1e-4, period=0.008),
            gain=forcectl.AdaptiveGain([0.7, 0.7], 1e-5, 0.01, [0.002, 0.001]),
        )
        twin = roundtrip(ctl, protocol)
        assert isinstance(twin, forcectl.ForceController)
        assert twin.selection == [1, 2] and twin.loop_gain.tobytes() == ctl.loop_gain.tobytes()
        a, b = controller_run(ctl), controller_run(twin)
        assert a == b, type(law).__name__
        # The adaptation ran: the estimate moved off the nominal stiffness.
        assert twin.estimate is not None and twin.estimate[0] != 350.0
        with pytest.raises(TypeError, match="ForceController.*stepped"):
            pickle.dumps(ctl)


def test_a_force_controller_on_a_stepped_outer_law_refuses_to_pickle() -> None:
    law = forcectl.OuterLaw(kp=0.002, ki=0.01, max=0.5)
    law.step(5.0, 3.0)
    ctl = forcectl.ForceController(law, range=200.0, max_speed=1.0, max_deviation=0.1)
    with pytest.raises(TypeError, match="OuterLaw.*stepped"):
        pickle.dumps(ctl)
    law.reset()
    ctl = forcectl.ForceController(law, range=200.0, max_speed=100.0, max_deviation=0.1)
    twin = copy.deepcopy(ctl)
    # Pérez-Ubeda et al. 2020 PI from rest, within the guard's step of 0.2: u = K_p e + K_i T e.
    assert twin.step(4.0, 10.0)[0] == pytest.approx(0.002 * 6.0 + 0.01 * 0.002 * 6.0, rel=1e-12)
