"""Identification of the force loop from a logged run or from arrays.

:func:`identify` fits the ARX model ``A(z⁻¹) y = z⁻ᵈ B(z⁻¹) u + c + e`` from
the command ``u`` to the measured force ``y`` (the Rust
``forcectl_sim::identify``: delay and orders chosen by Akaike's criterion on
a held-out part, refined to the output-error model by Steiglitz-McBride) and
returns an :class:`IdentifiedModel` with its uncertainty. The design of
Nemec & Zlajpah 1994 (root locus, critical gain, gain for a damping ratio)
then runs on :meth:`IdentifiedModel.tf_plant` through :class:`ForceLoop`
with ``stiffness = 1`` (the identified gain already contains ``K_se``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _forcectl
from ._forcectl import ForceLoop, TfPlant

__all__ = ["IdentifiedModel", "identify", "read_model"]


@dataclass(frozen=True)
class IdentifiedModel:
    """An identified force-loop plant ``H(z) = z⁻ᵈ B(z⁻¹)/A(z⁻¹)`` (force per command unit)."""

    #: Delay ``d``, samples.
    delay: int
    #: ``a1 … a_na`` (the leading 1 of ``A`` implied).
    a: List[float]
    #: ``b0 … b_{nb-1}``, the coefficients of ``u(k-d) …``.
    b: List[float]
    #: The offset ``c``.
    offset: float
    #: Sampling period, s.
    period: float
    #: ``[a…, b…, c]`` and its covariance, standard deviations and 95 % intervals.
    theta: List[float]
    covariance: np.ndarray
    std: List[float]
    ci95: List[Tuple[float, float]]
    #: Residual standard deviation, N.
    noise_std: float
    #: Simulation fit on the held-out part, %.
    validation_fit: float
    #: ``"output-error"`` or ``"arx"``.
    method: str = "output-error"
    #: The contact stiffness from the log, force per command unit (None if not known).
    k_se: Optional[float] = None
    #: Everything else the identification returned (ranges, series, AIC).
    extra: Dict[str, Any] = field(default_factory=dict)

    @classmethod
    def _from_dict(cls, d: Dict[str, Any]) -> "IdentifiedModel":
        keys = {"delay", "a", "b", "offset", "period", "theta", "covariance", "std", "ci95", "noise_std",
                "validation_fit", "method", "k_se"}
        return cls(
            delay=int(d["delay"]),
            a=list(d["a"]),
            b=list(d["b"]),
            offset=float(d["offset"]),
            period=float(d["period"]),
            theta=list(d["theta"]),
            covariance=np.asarray(d["covariance"], dtype=float),
            std=list(d["std"]),
            ci95=[tuple(c) for c in d["ci95"]],
            noise_std=float(d["noise_std"]),
            validation_fit=float(d["validation_fit"]),
            method=str(d["method"]),
            k_se=d.get("k_se"),
            extra={k: v for k, v in d.items() if k not in keys},
        )

    @property
    def num(self) -> List[float]:
        """Numerator of ``H`` in ascending powers of ``z⁻¹`` (``d`` leading zeros)."""
        return [0.0] * self.delay + list(self.b)

    @property
    def den(self) -> List[float]:
        """Denominator of ``H`` in ascending powers of ``z⁻¹``."""
        return [1.0] + list(self.a)

    def poles(self) -> np.ndarray:
        """Roots of ``A`` (numpy's companion-matrix roots)."""
        return np.roots(self.den)

    def tf_plant(self) -> TfPlant:
        """``H`` as a :class:`TfPlant` (it must be stable)."""
        return TfPlant(self.num, self.den, period=self.period)

    def force_loop(self, xi: float = 0.997) -> ForceLoop:
        """The force loop of eq. 9 around ``H`` with ``stiffness = 1``."""
        return ForceLoop(self.tf_plant(), stiffness=1.0, xi=xi)

    def to_transfer_function(self) -> Any:
        """``H`` as a discrete :class:`control.TransferFunction` (dt = the period)."""
        from .interop import _control

        n = max(len(self.num), len(self.den))
        pad = lambda c: list(c) + [0.0] * (n - len(c))  # noqa: E731
        return _control().tf(pad(self.num), pad(self.den), self.period)


def identify(
    log_or_arrays: Union[str, "os.PathLike[str]", Tuple[Sequence[float], Sequence[float]]],
    *,
    period: Optional[float] = None,
    orders: Optional[Tuple[int, int, int]] = None,
    axis: Optional[int] = None,
    max_order: int = 4,
    max_delay: int = 10,
    validation_fraction: float = 0.3,
    offset: bool = True,
    method: str = "output-error",
    contact_force: float = 0.5,
) -> IdentifiedModel:
    """Identifies the force loop's plant.

    ``log_or_arrays`` is a forcectl MCAP log (``/controller u`` and ``/force``
    of one axis, joined on tick time, inside the excitation window) or a pair
    ``(u, y)`` of command and force sampled every ``period`` s. ``orders =
    (d, na, nb)`` (arrays only) fits that candidate without the search.
    Bad data raise :class:`IdentifyError`, a log without the needed channels
    :class:`SeriesError` (both ``ValueError``), saying what to record instead.
    """
    kw = dict(max_order=max_order, max_delay=max_delay, validation_fraction=validation_fraction,
              offset=offset, method=method, contact_force=contact_force)
    if isinstance(log_or_arrays, (str, os.PathLike)):
        if orders is not None:
            raise ValueError("orders: only with arrays; a log is searched over delays and orders")
        return IdentifiedModel._from_dict(_forcectl.identify_log(log_or_arrays, axis=axis, **kw))
    if period is None:
        raise ValueError("period: give the sampling period in s with arrays")
    u, y = log_or_arrays
    d = _forcectl.identify_arrays(
        np.asarray(u, dtype=float).tolist(), np.asarray(y, dtype=float).tolist(), period=period, orders=orders, **kw
    )
    return IdentifiedModel._from_dict(d)


def read_model(path: Union[str, "os.PathLike[str]"]) -> IdentifiedModel:
    """Reads a model file written by ``forcectl identify --model``."""
    return IdentifiedModel._from_dict(_forcectl.read_model(path))
