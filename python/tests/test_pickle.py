"""Pickling of the objects a user sends to Dask workers (plants and force
laws): the copy, made again by the constructor from the Rust block's own
fields, gives the original's results bit for bit."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import forcectl

PROTOCOLS = [0, 2, pickle.HIGHEST_PROTOCOL]


def roundtrip(obj: object, protocol: int) -> object:
    return pickle.loads(pickle.dumps(obj, protocol=protocol))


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
