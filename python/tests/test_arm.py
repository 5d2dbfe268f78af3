"""Pérez-Ubeda et al.'s elastic-joint UR3 (eq. 1–2) from Python: closed-form steady states."""

import pathlib

import numpy as np
import pytest

import forcectl

Q0 = np.array([0.3, -1.3, 1.8, -2.1, -np.pi / 2, 1.8])


def test_at_rest_without_command_stays_at_rest() -> None:
    arm = forcectl.ElasticArm()
    np.testing.assert_array_equal(arm.link_position, Q0)
    arm.step(steps=20_000)
    assert arm.time == pytest.approx(1.0, rel=1e-12)
    # Exact (ZOH) steps: only rounding moves it, 1e-10 rad over 20 000 steps.
    np.testing.assert_allclose(arm.link_position, Q0, rtol=0, atol=1e-10)
    np.testing.assert_allclose(arm.motor_position, Q0, rtol=0, atol=1e-10)
    np.testing.assert_allclose(arm.link_velocity, 0.0, atol=1e-10)
    assert arm.energy < 1e-18


@pytest.mark.parametrize("joint", [1, 2, 4])
def test_motor_torque_against_a_held_link_winds_the_spring(joint: int) -> None:
    # Motor torque τ on one joint and −τ on its link: no net torque and no
    # friction to ground, so the momentum M q̇ + B θ̇ stays 0 and the spring
    # damping D settles the joint at θ − q = τ/K, with the link moved by
    # −B/(M + B) τ/K and the motor by M/(M + B) τ/K.
    arm = forcectl.ElasticArm()
    tau = np.zeros(6)
    tau[joint] = 5.0
    arm.step(tau, tau_ext=-tau, steps=100_000)
    k, m, b = arm.stiffness[joint], arm.link_inertia[joint], arm.motor_inertia[joint]
    assert arm.spring_torque[joint] == pytest.approx(5.0, rel=1e-6)
    # Positions of order 1 rad after 10⁵ steps: rounding of 1e-9 rad.
    assert arm.link_position[joint] - Q0[joint] == pytest.approx(-b / (m + b) * 5.0 / k, abs=1e-9)
    assert arm.motor_position[joint] - Q0[joint] == pytest.approx(m / (m + b) * 5.0 / k, abs=1e-9)
    others = np.arange(6) != joint
    np.testing.assert_allclose(arm.link_position[others], Q0[others], atol=1e-9)


def test_plate_under_the_tool_pushes_with_k_delta() -> None:
    z = forcectl.ElasticArm().tcp_pose[2, 3]
    # The ball (5 mm) 0.1 mm into a polymer plate (1e6 N/m): 100 N up.
    arm = forcectl.ElasticArm(surface_z=z - 0.005 + 1e-4)
    np.testing.assert_allclose(arm.contact_wrench, [0, 0, 100.0, 0, 0, 0], atol=1e-6)
    # Free, the arm is pushed off the plate: the contact opens and the TCP rises.
    arm.step(steps=2000)
    assert arm.tcp_pose[2, 3] > z
    assert arm.contact_wrench[2] < 100.0
    # A wrench applied on the tool moves it the same way as the plate's.
    free, plated = forcectl.ElasticArm(), forcectl.ElasticArm(surface_z=z - 0.005 + 1e-4)
    free.step(wrench=[0, 0, 100.0, 0, 0, 0])
    plated.step()
    np.testing.assert_allclose(free.link_velocity, plated.link_velocity, rtol=1e-9, atol=1e-15)


def test_elastic_arm_refuses_bad_arguments() -> None:
    with pytest.raises(forcectl.ConfigError) as e:
        forcectl.ElasticArm(q=[0.0, 1.0])
    assert e.value.field == "q.size"
    with pytest.raises(forcectl.ModelError):
        forcectl.ElasticArm("/nonexistent.urdf")
    with pytest.raises(ValueError, match="material"):
        forcectl.ElasticArm(surface_z=0.0, material="wood")
    with pytest.raises(TypeError):
        forcectl.ElasticArm().step("torque")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        forcectl.ElasticArm(stiffness=1.0)  # type: ignore[call-arg]


def test_the_built_in_ur3_and_a_parameter_file_in_its_place(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The UR3 of models/ is built into the module: it loads from any working
    # directory. A parameter file given alone replaces only the parameters.
    monkeypatch.chdir(tmp_path)
    built_in = forcectl.ElasticArm()
    np.testing.assert_array_equal(built_in.stiffness, [13323.0, 13323.0, 4412.0, 2729.0, 2729.0, 2729.0])
    root = pathlib.Path(__file__).resolve().parents[2]
    text = (root / "models" / "ur3.toml").read_text()
    stiff = tmp_path / "stiff.toml"
    stiff.write_text(text.replace("stiffness = [13323.0, 13323.0, 4412.0, 2729.0, 2729.0, 2729.0]", "stiffness = [13323.0, 13323.0, 8824.0, 2729.0, 2729.0, 2729.0]"))
    arm = forcectl.ElasticArm(params=stiff)
    assert arm.stiffness[2] == 8824.0 and arm.stiffness[0] == 13323.0
    # The same wind-up as above on joint 2: half the deflection at twice the stiffness.
    tau = np.zeros(6)
    tau[2] = 5.0
    for a in (built_in, arm):
        a.step(tau, tau_ext=-tau, steps=100_000)
    wind = [a.motor_position[2] - a.link_position[2] for a in (built_in, arm)]
    assert wind[0] == pytest.approx(5.0 / 4412.0, rel=1e-6)
    assert wind[1] == pytest.approx(wind[0] / 2, rel=1e-6)
    with pytest.raises(forcectl.ModelError, match="missing.toml"):
        forcectl.ElasticArm(params=tmp_path / "missing.toml")
