"""Pérez-Ubeda et al.'s experiments on the simulated UR3 (Pérez-Ubeda et al. 2020, §6).

Each function runs the Rust experiment of ``forcectl_sim::scenario::ur3``
(its runs in parallel, the GIL released) and returns its runs as
:class:`TaskRun` frames with the force traces and the metrics:

- :func:`inner_loops` — §6.1, Fig. 6–8: the absolute, incremental and
  velocity inner loops along a lateral stroke on polymer and aluminium;
- :func:`outer_laws` — §6.2, Fig. 9–10, Tables 6–7: P, PV, PD, PI, PIV and
  P+FF on the velocity loop;
- :func:`polishing` — §6.3, Fig. 11–12, Table 8: polishing with the pad
  under PIV at two references and without force control.

Every experiment has a ``'quick'`` protocol (the default: a shorter stroke,
a few seconds of computing) and the ``'full'`` one of ``REPRODUCTION.md``;
``stroke=(from, to, speed)`` (m, m, m/s) overrides either.

The set-up they share: the UR3 of ``models/`` (elastic joints, link
encoders, 50 µs fine step), its motion loop every 8 ms, a 5 mm ball tool
pointing down at x = −0.30 m, the stroke along +y at z = 0.10 m, the
HEX-EB165 sensor model (500 Hz, 0.1 N noise and resolution), 5 N.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _forcectl
from ._frame import Frame, Runs, field_names

__all__ = [
    "InnerLoops",
    "InnerRun",
    "OuterLaws",
    "OuterRun",
    "PolishRun",
    "Polishing",
    "TaskRun",
    "inner_loops",
    "outer_laws",
    "polishing",
]

#: Trace columns of a Rust task record and their names here.
_TASK_FIELDS = field_names(_forcectl.TASK_COLUMNS)

Stroke = Tuple[float, float, float]


class TaskRun(Frame):
    """The record of one contact task on the UR3 (one row per 8 ms period).

    Fields
    ------
    time : s
    phase : the task's phase code (0 idle, 1 approach, 2 impact, 3 tracking, 4 lost, 5 depart, 6 done)
    force_ref : N, the reference ``F_d``
    force : N, the conditioned normal force the controller used
    true_force : N, the true normal force
    fx, fy, fz : N, the measured force on the tool (base frame)
    x, y, z : m, the TCP position
    rot_x, rot_y, rot_z : rad, the orientation error from the path
    path_s : m, the distance along the path
    command : the normal command sent (m of a position or increment, m/s of a twist)
    u : the outer law's output along the normal (m or m/s)
    gain_scale : the impact phase's scaling of the law's gains
    kz : N/m, Pérez-Ubeda et al. 2020 eq. 12's Cartesian stiffness ``K_z`` along the normal
    active_k : the loop's active stiffness along the normal, N/m (N s/m for a velocity loop)
    contact : bool, the true normal force is positive

    Attributes
    ----------
    label : str
        A short name of the run.
    outcome : str
        ``'completed'``, ``'stopped'`` (the guard's force stop, the
        emergency stop of §6.1.1, or a sensor fault) or ``'timeout'``.
    events : list of (float, str)
        Phase changes, guard faults, path start and end, stops: time (s) and what.
    period : float
        The robot period, s.
    stroke : (float, float) or None
        Start and end of the stroke, s (``None`` if it never started).
    contact_time : float or None
        The first contact, s.
    contact_losses : int
        Changes into the lost phase.
    emergency_stop : float or None
        Time of the force stop, s.
    metrics : dict or None
        Over the stroke (Pérez-Ubeda et al. 2020 Tables 6 and 8), the pick band ±1 N:
        ``mean``, ``std`` (with n − 1), ``max``, ``min``, ``force_ref``,
        ``band`` (N), ``error_pct`` (100 |mean − F_d|/F_d, %), ``duration``
        (s), ``samples``, ``below``/``above`` (samples outside the band),
        ``below_excursions``/``above_excursions`` (runs of them), and
        ``below_per_minute``/``above_per_minute``; ``None`` if the stroke
        never started.
    """

    __slots__ = ("label", "outcome", "events", "period", "stroke", "contact_time", "contact_losses", "emergency_stop", "metrics")

    def __init__(self, raw: Dict[str, Any], label: str) -> None:
        cols = raw["columns"]
        arrays = {ours: cols[theirs] for theirs, ours in _TASK_FIELDS.items()}
        arrays["contact"] = arrays["contact"] != 0.0
        super().__init__(arrays)
        for name in ("outcome", "period", "stroke", "contact_time", "contact_losses", "emergency_stop"):
            object.__setattr__(self, name, raw[name])
        object.__setattr__(self, "label", label)
        object.__setattr__(self, "events", list(raw["events"]))
        object.__setattr__(self, "metrics", None if raw["metrics"] is None else dict(raw["metrics"]))

    @property
    def completed(self) -> bool:
        """Whether the task ran to its end."""
        return self.outcome == "completed"

    def window(self, field: str = "force") -> Tuple[np.ndarray, np.ndarray]:
        """The samples of ``field`` over the stroke, with their times (s);
        empty if the stroke never started."""
        if self.stroke is None:
            return np.empty(0), np.empty(0)
        a, b = self.stroke
        keep = (self.time >= a) & (self.time <= b)
        return self.time[keep], self[field][keep]

    def plot(self, ax: Any = None, *, reference: bool = True) -> Any:
        """Plots the force (and the reference) against time; returns the axes."""
        from .plot import force_traces

        return force_traces([self], labels=[self.label], ax=ax, reference=reference)


class InnerRun(TaskRun):
    """One run of §6.1 (a :class:`TaskRun`).

    Attributes
    ----------
    loop : str
        ``'absolute'``, ``'incremental'`` or ``'velocity'``.
    loop_name : str
        The loop's long name.
    plate : str
        ``'polymer'`` or ``'aluminium'``.
    segments : Frame
        The stroke cut into equal parts: ``y`` (m, the middle), ``kz`` (N/m,
        eq. 12's ``K_z`` there), ``active_k`` (N/m, the loop's ``1/C_zz``),
        ``mean`` and ``std`` of the force (N).
    drift : float
        ``(last − first)/first`` of the segment means (NaN without segments).
    worst_segment_error : float
        The largest ``|mean − F_d|/F_d`` of the segments.
    """

    __slots__ = ("loop", "loop_name", "plate", "segments", "drift", "worst_segment_error")

    def __init__(self, raw: Dict[str, Any]) -> None:
        super().__init__(raw, f"{raw['loop']} on {raw['plate']}")
        for name in ("loop", "loop_name", "plate", "drift", "worst_segment_error"):
            object.__setattr__(self, name, raw[name])
        object.__setattr__(self, "segments", Frame(raw["segments"]))


class OuterRun(TaskRun):
    """One run of §6.2 (a :class:`TaskRun`).

    Attributes
    ----------
    law : str
        ``'p'``, ``'pv'``, ``'pd'``, ``'pi'``, ``'piv'`` or ``'p_ff'``.
    law_name : str
        Table 6's name (``'P'``, ``'PV'``, ``'PD'``, ``'PI'``, ``'PIV'``, ``'P+FF'``).
    derivative : str
        How PD's ``K_df`` is read: ``'per_sample'`` (on ``e(k) − e(k−1)``,
        the PD of Table 6) or ``'as_printed'`` (on ``de/dt``).
    impact : dict or None
        From the first contact to the stroke, band ±0.5 N: ``peak`` (N),
        ``overshoot_pct`` (%), ``time_to_reference`` and ``settling_time`` (s; NaN if not reached).
    points : list of int or None
        Table 7's points by our documented rule.
    total : float or None
        Their weighted total (Table 7's weights).
    """

    __slots__ = ("law", "law_name", "derivative", "impact", "points", "total")

    def __init__(self, raw: Dict[str, Any]) -> None:
        label = raw["law_name"] + (" (K_df as printed)" if raw["derivative"] == "as_printed" else "")
        super().__init__(raw, label)
        for name in OuterRun.__slots__:
            object.__setattr__(self, name, raw[name])


class PolishRun(TaskRun):
    """One run of §6.3 (a :class:`TaskRun`).

    Attributes
    ----------
    kind : str
        ``'controlled'`` (PIV on the velocity loop) or ``'uncontrolled'``
        (the position-only program).
    reference : float
        The reference, N (for the position-only run: the force it is set for
        on the nominal plate).
    """

    __slots__ = ("kind", "reference")

    def __init__(self, raw: Dict[str, Any]) -> None:
        f = raw["force_ref"]
        label = f"{f:g} N with force control" if raw["kind"] == "controlled" else "without force control"
        super().__init__(raw, label)
        object.__setattr__(self, "kind", raw["kind"])
        object.__setattr__(self, "reference", f)


class InnerLoops(Runs[InnerRun]):
    """The six runs of §6.1: loops × plates (absolute, incremental, velocity;
    polymer, aluminium)."""

    def get(self, loop: str, plate: str) -> InnerRun:
        """The run of ``loop`` on ``plate``."""
        for r in self:
            if r.loop == loop and r.plate == plate:
                return r
        raise KeyError(f"no run of loop {loop!r} on {plate!r}")

    def plot(self, axes: Any = None) -> Any:
        """Pérez-Ubeda et al. 2020 Fig. 6–8 (:func:`forcectl.plot.inner_loops`); returns the axes."""
        from .plot import inner_loops as draw

        return draw(self, axes=axes)


class OuterLaws(Runs[OuterRun]):
    """The runs of §6.2: Table 6's six laws, then PD with ``K_df`` as printed."""

    def get(self, law: str, derivative: str = "per_sample") -> OuterRun:
        """The run of ``law`` (``'p'``, ``'pv'``, …; PD read as ``derivative``)."""
        for r in self:
            if r.law == law and (law != "pd" or r.derivative == derivative):
                return r
        raise KeyError(f"no run of law {law!r}")

    def plot(self, axes: Any = None) -> Any:
        """Pérez-Ubeda et al. 2020 Fig. 9–10 (:func:`forcectl.plot.outer_laws`); returns the axes."""
        from .plot import outer_laws as draw

        return draw(self, axes=axes)


class Polishing(Runs[PolishRun]):
    """The runs of §6.3: PIV at each reference, then the position-only program."""

    @property
    def controlled(self) -> List[PolishRun]:
        """The runs with force control."""
        return [r for r in self if r.kind == "controlled"]

    @property
    def uncontrolled(self) -> PolishRun:
        """The position-only run."""
        return next(r for r in self if r.kind == "uncontrolled")

    def plot(self, axes: Any = None) -> Any:
        """Pérez-Ubeda et al. 2020 Fig. 11–12 and Table 8 (:func:`forcectl.plot.polishing`); returns the axes."""
        from .plot import polishing as draw

        return draw(self, axes=axes)


def inner_loops(
    *,
    protocol: str = "quick",
    stroke: Optional[Stroke] = None,
    plate_height: float = 0.0,
    kp_position: Optional[float] = None,
    kp_velocity: Optional[float] = None,
    force_ref: Optional[float] = None,
    segments: Optional[int] = None,
) -> InnerLoops:
    """Pérez-Ubeda et al. 2020 §6.1 (Fig. 6–8): the three inner loops on both plates.

    The absolute and incremental position loops map by the Jacobian inverse
    and run a P law (``kp_position``) with the constant feed-forward that
    gives ``F_d`` at the start of the stroke (eq. 45, 53); the velocity loop
    (eq. 25's integral, Jacobian transpose) runs Table 6's P law
    (``kp_velocity``).

    Parameters
    ----------
    protocol : {'quick', 'full'}
        ``'quick'``: y = 0.16 → 0.28 m at 1 mm/s (120 s simulated, four
        segments); ``'full'``: y = 0.04 → 0.28 m (240 s, six segments).
    stroke : (float, float, float), optional
        ``(from, to, speed)``: the stroke's first and last y (m) and its speed (m/s).
    plate_height : float
        Height of the real plate above the programmed surface, m.
    kp_position : float, optional
        ``K_pf`` of the position loops, m/N (default 1e-4).
    kp_velocity : float, optional
        ``K_pf`` of the velocity loop, (m/s)/N (default 1e-3).
    force_ref : float, optional
        The reference, N (default 5).
    segments : int, optional
        Parts the stroke is cut into for :attr:`InnerRun.segments`.

    Returns
    -------
    InnerLoops

    Raises
    ------
    ConfigError
        An argument is refused, or the stroke leaves the UR3's reach.
    ModelError
        The UR3 model built in from ``models/`` was refused (only after an
        edit of those files).
    """
    raw = _forcectl.ur3_inner(
        protocol=protocol,
        stroke=stroke,
        plate_height=plate_height,
        kp_position=kp_position,
        kp_velocity=kp_velocity,
        force_ref=force_ref,
        segments=segments,
    )
    return InnerLoops([InnerRun(r) for r in raw])


def outer_laws(
    *,
    protocol: str = "quick",
    stroke: Optional[Stroke] = None,
    material: str = "polymer",
    force_ref: Optional[float] = None,
) -> OuterLaws:
    """Pérez-Ubeda et al. 2020 §6.2 (Fig. 9–10, Tables 6–7): the outer laws on the velocity loop.

    P, PV, PD, PI, PIV and P+FF with Table 6's gains (``K_pf`` = 0.001
    (m/s)/N, ``K_if`` = 0.0001 (m/s)/(N s), ``K_vf`` = 0.03, FF = 1e-6
    (m/s)/N; PD's ``K_df`` on the per-sample difference), then PD with
    ``K_df`` on ``de/dt`` as printed.

    Parameters
    ----------
    protocol : {'quick', 'full'}
        ``'quick'``: y = 0 → 0.06 m at 2 mm/s (30 s); ``'full'``: to 0.12 m (60 s).
    stroke : (float, float, float), optional
        ``(from, to, speed)`` in m, m, m/s.
    material : {'polymer', 'aluminium'}
        The plate.
    force_ref : float, optional
        The reference, N (default 5).

    Returns
    -------
    OuterLaws

    Raises
    ------
    ConfigError
        An argument is refused, or the stroke leaves the UR3's reach.
    ModelError
        The UR3 model built in from ``models/`` was refused (only after an
        edit of those files).
    """
    raw = _forcectl.ur3_outer(protocol=protocol, stroke=stroke, material=material, force_ref=force_ref)
    return OuterLaws([OuterRun(r) for r in raw])


def polishing(
    *,
    protocol: str = "quick",
    stroke: Optional[Stroke] = None,
    forces: Optional[Tuple[float, float]] = None,
    uncontrolled_force: Optional[float] = None,
    height: Optional[float] = None,
    slope: Optional[float] = None,
) -> Polishing:
    """Pérez-Ubeda et al. 2020 §6.3 (Fig. 11–12, Table 8): polishing with and without force control.

    The ball with the polishing pad in series (1·10⁴ N/m) on an aluminium
    plate that is not where the program assumes it (by default 1 mm lower
    at the start and falling by 5 mm per m along the stroke). With force
    control: PIV with Table 6's gains on the velocity loop at each of
    ``forces``; without: the same loop following the path set at the depth
    where the force would be ``uncontrolled_force`` on the nominal plate.

    Parameters
    ----------
    protocol : {'quick', 'full'}
        ``'quick'``: y = 0 → 0.1 m at 2 mm/s (50 s); ``'full'``: to 0.2 m (100 s).
    stroke : (float, float, float), optional
        ``(from, to, speed)`` in m, m, m/s.
    forces : (float, float), optional
        The references with force control, N (default 5 and 10).
    uncontrolled_force : float, optional
        The force the position-only program is set for, N (default 5).
    height : float, optional
        Height of the real plate above the programmed surface at y = 0, m (default −1e-3).
    slope : float, optional
        Its slope along +y, dz/dy (default −5e-3).

    Returns
    -------
    Polishing

    Raises
    ------
    ConfigError
        An argument is refused, or the stroke leaves the UR3's reach.
    ModelError
        The UR3 model built in from ``models/`` was refused (only after an
        edit of those files).
    """
    raw = _forcectl.ur3_polishing(
        protocol=protocol,
        stroke=stroke,
        forces=forces,
        uncontrolled_force=uncontrolled_force,
        height=height,
        slope=slope,
    )
    return Polishing([PolishRun(r) for r in raw])
