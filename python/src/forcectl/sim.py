"""Plants, the force step scenario and the design tools of ``forcectl-sim``."""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import _forcectl
from ._forcectl import (
    ElasticArm,
    ForceLoop,
    JointPlant,
    SplitJoint,
    TfPlant,
    contact_losses,
    joint_loop_plant,
    riko106_joint_params,
)
from ._frame import Frame, Runs, field_names

__all__ = [
    "AdaptiveRun",
    "ElasticArm",
    "ForceLoop",
    "JointPlant",
    "SplitJoint",
    "StepResponse",
    "StiffnessChange",
    "TfPlant",
    "contact_losses",
    "joint_loop_plant",
    "riko106_joint_params",
    "step_metrics",
    "step_response",
    "stiffness_change",
]


class StepResponse(Frame):
    """Trace of a force step (one row per main tick, sampled before the law runs).

    Fields
    ------
    time : s
    force_ref : N, the reference ``F_d``
    force : N, the measured force the law sees
    command : rad, the law's output ``q_d(k)``
    position : rad, the plant's position (``y`` of a ``TfPlant``, ``q`` of the joint)
    contact : bool, in contact at the tick

    Attributes
    ----------
    metrics : dict
        ``rise_time`` (s), ``overshoot_pct`` (%), ``settling_time`` (s),
        ``steady_state_error`` (N), ``peak`` (N), ``max_force`` (N),
        ``contact_losses``; NaN where a quantity is not reached.
    """

    __slots__ = ("metrics",)

    def __init__(self, arrays: Dict[str, Any], metrics: Dict[str, float]) -> None:
        super().__init__(arrays)
        object.__setattr__(self, "metrics", dict(metrics))

    def plot(self, ax: Any = None, *, label: Optional[str] = None, reference: bool = True) -> Any:
        """Plots the force (and the reference) against time; returns the axes."""
        from .plot import force_traces

        return force_traces([self], labels=[label] if label else None, ax=ax, reference=reference)


def step_response(
    plant: Union[TfPlant, SplitJoint, None] = None,
    *,
    gain: float = 0.06,
    stiffness: float = 350.0,
    xi: float = 0.997,
    force_ref: float = 70.0,
    max_command: float = 100.0,
    max_rate: float = 1e4,
    duration: float = 3.0,
    band: float = 0.02,
) -> StepResponse:
    """Simulates a force step under the incremental PI of Nemec & Zlajpah 1994 eq. 9.

    At ``t = 0`` the joint rests on the surface with no force and the force
    reference steps to ``force_ref``; every main tick the law computes
    ``q_d(k) = q_d(k-1) + K_f (e(k) - ξ e(k-1))``, ``e = F_d - F``, against
    a unilateral contact ``F = K_se max(0, q)``.

    Parameters
    ----------
    plant : TfPlant or SplitJoint, optional
        The plant: a discrete ``G(z)`` at the loop period (default: Nemec & Zlajpah's
        printed ``G(z)``, 10 ms), or the joint model under the split timing.
    gain : float
        ``K_f``, rad/N (Nemec & Zlajpah 1994: 0.06).
    stiffness : float
        ``K_se``, N/rad (Nemec & Zlajpah 1994: 350).
    xi : float
        The PI zero ``ξ`` in [0, 1] (Nemec & Zlajpah 1994: 0.997).
    force_ref : float
        ``F_d`` after the step, N (> 0).
    max_command, max_rate : float
        Limits of ``|q_d|`` (rad) and ``|dq_d/dt|`` (rad/s).
    duration : float
        Simulated time, s.
    band : float
        Settling band of the metrics, fraction of ``F_d``.

    Returns
    -------
    StepResponse

    Raises
    ------
    ConfigError
        A parameter breaks its rule; the message names it and its value.
    """
    raw = _forcectl.step_response(
        plant,
        gain=gain,
        stiffness=stiffness,
        xi=xi,
        force_ref=force_ref,
        max_command=max_command,
        max_rate=max_rate,
        duration=duration,
        band=band,
    )
    metrics = raw.pop("metrics")
    arrays = {ours: raw[theirs] for theirs, ours in _STEP_FIELDS.items()}
    arrays["contact"] = arrays["contact"] != 0.0
    return StepResponse(arrays, metrics)


def step_metrics(
    t: npt.ArrayLike,
    y: npt.ArrayLike,
    *,
    target: float,
    initial: float = 0.0,
    t0: float = 0.0,
    band: float = 0.02,
) -> Dict[str, float]:
    """Step-response metrics of ``y(t)`` (the simulator's definitions).

    Parameters
    ----------
    t, y : array_like
        Sample times (s, increasing) and values.
    target : float
        The value the step goes to (units of ``y``).
    initial : float
        The value before the step.
    t0 : float
        Time of the step, s.
    band : float
        Settling band, fraction of the step.

    Returns
    -------
    dict
        ``rise_time`` (10–90 %, s), ``overshoot_pct`` (%), ``settling_time``
        (s after ``t0``), ``steady_state_error`` (``target`` minus the mean of
        the last 10 %), ``peak``; NaN where not reached.
    """
    return _forcectl.step_metrics_of(
        np.asarray(t, dtype=float), np.asarray(y, dtype=float), target=target, initial=initial, t0=t0, band=band
    )


#: Trace columns of the Rust adaptive scenario and their names here.
_ADAPTIVE_FIELDS = field_names(_forcectl.ADAPTIVE_COLUMNS)

#: Trace columns of the Rust force step and their names here.
_STEP_FIELDS = field_names(_forcectl.STEP_COLUMNS)


class AdaptiveRun(Frame):
    """Trace of one run of Nemec & Zlajpah's stiffness protocol (one row per main tick).

    Fields
    ------
    time : s
    force_ref : N, the reference ``F_d``
    force : N, the measured (anti-aliased) force the controller sees
    command : rad, the command of the tick
    position : rad, the plant's position
    contact : bool, in contact at the tick
    stiffness : N/rad, the true contact stiffness ``K_se``
    estimate : N/rad, the estimate ``K̂_se`` (NaN for the fixed gain)
    gain : rad/N, the law's ``K_f`` after the tick (``K_0 / K̂_se``, Nemec & Zlajpah 1994 eq. 17, when adapted)
    forgetting : the estimator's forgetting factor ``λ`` (NaN for the fixed gain)
    covariance : (s/rad)², the RLS covariance ``P`` (NaN for the fixed gain)
    updating : bool, the estimator updated at the tick

    Attributes
    ----------
    label : str
        ``'fixed'``, ``'adaptive'`` or ``'nominal'`` (fixed gain, no change).
    loss_times : ndarray
        Times of the contact losses after the first contact, s.
    metrics : dict
        ``contact_losses``, ``losses_after_change`` (counts), ``max_force``
        (N), ``settle_after_change`` (s after the change from which the force
        stays within ±``band`` of ``F_d``; NaN if it does not),
        ``final_gain`` (rad/N), ``final_estimate`` (N/rad); with the test
        step also its ``rise_time``, ``settling_time`` (s), ``overshoot_pct``
        (%), ``steady_state_error``, ``peak`` (N).
    """

    __slots__ = ("label", "loss_times", "metrics")

    def __init__(self, arrays: Dict[str, Any], label: str, loss_times: Any, metrics: Dict[str, float]) -> None:
        super().__init__(arrays)
        object.__setattr__(self, "label", label)
        object.__setattr__(self, "loss_times", np.asarray(loss_times, dtype=float))
        object.__setattr__(self, "metrics", dict(metrics))

    def plot(self, ax: Any = None, *, reference: bool = True) -> Any:
        """Plots the force (and the reference) against time; returns the axes."""
        from .plot import force_traces

        return force_traces([self], labels=[self.label], ax=ax, reference=reference)


class StiffnessChange(Runs[AdaptiveRun]):
    """Nemec & Zlajpah 1994 Fig. 5–6: the fixed and the adaptive gain (and optionally the
    nominal run) through one stiffness change.

    Attributes
    ----------
    fixed, adaptive : AdaptiveRun
        The runs with the fixed design gain and with the adaptive gain.
    nominal : AdaptiveRun or None
        The fixed gain without a change (``nominal=True``).
    design : dict
        ``nominal_stiffness`` (N/rad), ``xi``, ``zeta``, ``gain`` and
        ``critical_gain`` (rad/N) of the nominal loop, ``k0 = gain ·
        nominal_stiffness``.
    protocol : dict
        ``plant``, ``factor``, ``initial_force``, ``held_force``,
        ``test_force`` (N; NaN without a test step), ``change_at``,
        ``test_at``, ``duration`` (s), ``band`` (fraction of ``F_d``).
    """

    __slots__ = ("fixed", "adaptive", "nominal", "design", "protocol")

    def __init__(self, raw: Dict[str, Any]) -> None:
        runs = {name: _adaptive_run(raw[name], name) for name in ("fixed", "adaptive", "nominal") if name in raw}
        super().__init__(list(runs.values()))
        self.fixed = runs["fixed"]
        self.adaptive = runs["adaptive"]
        self.nominal: Optional[AdaptiveRun] = runs.get("nominal")
        self.design: Dict[str, float] = dict(raw["design"])
        self.protocol: Dict[str, Any] = dict(raw["protocol"])

    def plot(self, axes: Any = None) -> Any:
        """Nemec & Zlajpah 1994 Fig. 5–6: the forces, the gains and the estimated against the
        true stiffness (:func:`forcectl.plot.fixed_vs_adaptive`); returns the axes."""
        from .plot import fixed_vs_adaptive

        return fixed_vs_adaptive(self.fixed, self.adaptive, self.adaptive, axes=axes)


def _adaptive_run(raw: Dict[str, Any], label: str) -> AdaptiveRun:
    cols = raw["columns"]
    arrays = {ours: cols[theirs] for theirs, ours in _ADAPTIVE_FIELDS.items()}
    arrays["contact"] = arrays["contact"] != 0.0
    arrays["updating"] = arrays["updating"] != 0.0
    return AdaptiveRun(arrays, label, raw["loss_times"], raw["metrics"])


def stiffness_change(
    factor: float = 4.0,
    *,
    plant: str = "printed",
    test_step: bool = False,
    nominal: bool = False,
    xi: Optional[float] = None,
) -> StiffnessChange:
    """Nemec & Zlajpah 1994 Fig. 5–6: the fixed against the adaptive gain when the contact
    stiffness changes, run by ``forcectl_sim::scenario::stiffness``.

    The protocol: at ``t = 0`` the reference steps to 60 N at the nominal
    350 N/rad; at 2 s the stiffness is multiplied by ``factor`` (the force
    continuous: the contact point moves) and the reference steps to 70 N;
    with ``test_step`` the reference steps to 80 N at 3 s (run to 4.5 s,
    else to 5 s). The law is the incremental PI of Nemec & Zlajpah 1994 eq. 9 with ``ξ`` =
    ``xi`` and ``K_f`` for a damping ratio of 0.5 on the nominal loop (the
    root-locus design); the adaptive gain is ``K_f = K_0 / K̂_se`` (eq. 17)
    with the RLS estimate of eq. 16–18 (variable forgetting factor).

    Parameters
    ----------
    factor : float
        The stiffness after the change over the nominal one (> 0; Nemec & Zlajpah 1994
        Fig. 5: a rise, 4; a fall, 0.25).
    plant : {'printed', 'joint'}
        Nemec & Zlajpah's printed ``G(z)`` at 10 ms, or the joint model of eq. 5–8
        under the split timing of §3.
    test_step : bool
        Add the step to 80 N at 3 s (its metrics in ``metrics``).
    nominal : bool
        Also run the fixed gain without a change.
    xi : float, optional
        The PI zero ``ξ`` in [0, 1) (default: the protocol's, see
        ``forcectl_sim::scenario::stiffness::XI``).

    Returns
    -------
    StiffnessChange

    Raises
    ------
    ConfigError
        ``factor`` or ``xi`` is refused.
    DesignError
        The root-locus design found no gain for the damping ratio.
    """
    return StiffnessChange(
        _forcectl.stiffness_change(factor, plant=plant, test_step=test_step, nominal=nominal, xi=xi)
    )
