"""The printed G(z) of Nemec & Zlajpah 1994 with the PI of eq. 9 against python-control."""

import control
import numpy as np
import pytest

import forcectl

K_SE = 350.0
XI = 0.997


def closed_loop_reference(gain: float, k_se: float = K_SE) -> "control.TransferFunction":
    """Built with python-control alone from the printed coefficients."""
    num = [0.0, 0.0221, -0.0180, -0.0029, -0.00007]
    den = [1.0, -1.4488, 0.4738, -0.0005, -0.00004]
    g = control.tf(num, den, 0.01)
    pi = control.tf([gain, -gain * XI], [1.0, -1.0], 0.01)
    return control.feedback(pi * g * k_se, 1)


@pytest.mark.parametrize("gain", [0.02, 0.06, 0.1])
def test_step_response_equals_python_control_to_1e9(gain: float) -> None:
    r = forcectl.step_response(gain=gain, stiffness=K_SE, xi=XI, force_ref=70.0, duration=20.0)
    t = np.arange(len(r.time)) * 0.01
    ref = control.forced_response(closed_loop_reference(gain), T=t, U=np.full(len(t), 70.0))
    assert np.all(r.position >= 0.0), "the comparison needs the contact to hold (linear loop)"
    np.testing.assert_allclose(r.force, ref.outputs, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(r.time, t, rtol=1e-15, atol=1e-12)


@pytest.mark.parametrize("gain", [0.01, 0.06, 0.0997, 0.2244, 0.3])
def test_closed_loop_poles_equal_python_control(gain: float) -> None:
    ours = np.sort_complex(forcectl.ForceLoop(stiffness=K_SE, xi=XI).poles(gain))
    theirs = np.sort_complex(control.poles(closed_loop_reference(gain)))
    assert len(ours) == len(theirs) == 5
    np.testing.assert_allclose(ours, theirs, rtol=1e-9, atol=1e-9)


def test_exported_loop_is_python_controls_loop() -> None:
    lp = forcectl.ForceLoop()
    assert forcectl.to_transfer_function(forcectl.TfPlant.riko106()).dt == 0.01
    exported = forcectl.closed_loop(lp, 0.06)
    np.testing.assert_allclose(
        np.sort_complex(control.poles(exported)), np.sort_complex(lp.poles(0.06)), rtol=1e-9, atol=1e-12
    )
    # The DC gain of the closed loop with an integrator is exactly 1.
    assert control.dcgain(exported) == pytest.approx(1.0, rel=1e-9)


def test_critical_gain_has_a_pole_on_the_unit_circle_and_the_zeta_gain_its_damping() -> None:
    lp = forcectl.ForceLoop()
    k = lp.critical_gain()
    assert np.max(np.abs(lp.poles(k))) == pytest.approx(1.0, abs=1e-8)
    assert np.max(np.abs(lp.poles(0.99 * k))) < 1.0
    # Closed form of the design module: a real pole through z = -1.
    num = np.array([0.0, 0.0221, -0.0180, -0.0029, -0.00007])
    den = np.array([1.0, -1.4488, 0.4738, -0.0005, -0.00004])
    powers = (-1.0) ** np.arange(5)
    assert k == pytest.approx(-2 * (den @ powers) / (K_SE * (1 + XI) * (num @ powers)), rel=1e-8)
    kz = lp.gain_for_damping(0.5)
    assert lp.dominant_damping(kz) == pytest.approx(0.5, abs=1e-6)
    assert k / kz == pytest.approx(2.25, abs=0.01)


def test_tf_plant_steps_the_difference_equation() -> None:
    g = forcectl.TfPlant([0.0, 0.5], [1.0, -0.5], period=0.01)
    # y(k) = 0.5 y(k-1) + 0.5 u(k-1): a unit step gives 0, 0.5, 0.75, 0.875.
    np.testing.assert_allclose(g.run(np.ones(4)), [0.0, 0.5, 0.75, 0.875], rtol=0, atol=1e-15)
    assert g.dc_gain == pytest.approx(1.0)
    np.testing.assert_allclose(g.poles(), [0.5])
