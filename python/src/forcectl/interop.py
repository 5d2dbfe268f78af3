"""python-control interoperability: forcectl plants and loops as
:class:`control.TransferFunction` objects.

Coefficients are exchanged as they are: a ``TfPlant`` stores ``num`` and
``den`` in ascending powers of ``z⁻¹`` with equal lengths, which read in
descending powers of ``z`` are python-control's convention for the same
transfer function.
"""

from __future__ import annotations

from typing import Any

from ._forcectl import ForceLoop, TfPlant

__all__ = ["closed_loop", "open_loop", "pi_controller", "to_transfer_function"]


def _control() -> Any:
    try:
        import control
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("this needs python-control: pip install 'forcectl[control]'") from e
    return control


def to_transfer_function(plant: TfPlant) -> Any:
    """The plant ``G(z)`` as a discrete :class:`control.TransferFunction` (dt = its period)."""
    if not isinstance(plant, TfPlant):
        raise TypeError(f"plant: expected a TfPlant, got {type(plant).__name__}")
    return _control().tf(plant.num, plant.den, plant.period)


def pi_controller(gain: float, xi: float, period: float) -> Any:
    """Nemec & Zlajpah 1994 eq. 9 as a transfer function: ``K_f (1 - ξ z⁻¹)/(1 - z⁻¹)``."""
    return _control().tf([gain, -gain * xi], [1.0, -1.0], period)


def open_loop(loop: ForceLoop, gain: float) -> Any:
    """``L(z) = K_se · PI(z) · G(z)`` at force gain ``gain`` (rad/N), from the
    force error (N) to the measured force (N)."""
    if not isinstance(loop, ForceLoop):
        raise TypeError(f"loop: expected a ForceLoop, got {type(loop).__name__}")
    g = to_transfer_function(loop.plant)
    return pi_controller(gain, loop.xi, loop.period) * g * loop.stiffness


def closed_loop(loop: ForceLoop, gain: float) -> Any:
    """The closed force loop ``L/(1 + L)`` from ``F_d`` to ``F`` (python-control's ``feedback``)."""
    return _control().feedback(open_loop(loop, gain), 1)
