"""Type stub of the extension module ``forcectl._forcectl`` (the Rust bindings).

Per-axis arguments (``_ArrayLike`` below) take a number, used on every axis,
or a sequence / 1-D array with one value per axis; a block's axis count
(1 to 6) is the length of its first per-axis argument with more than one entry. Series take a 1-D array for a
one-axis block or a ``(samples, axes)`` array. Results are ``float64``
arrays. Units: N, rad (or m), s; gains in output units per newton.
"""

import os
from types import TracebackType
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

from ._frame import Frame

_FloatArray = npt.NDArray[np.float64]
_ComplexArray = npt.NDArray[np.complex128]
_ArrayLike = Union[float, npt.ArrayLike]
_PathLike = Union[str, "os.PathLike[str]"]

__all__ = [
    "ADAPTIVE_COLUMNS",
    "AdaptiveGain",
    "ConfigError",
    "DesignError",
    "ElasticArm",
    "ForceController",
    "ForceLoop",
    "ForcectlError",
    "IdentifyError",
    "IncrementalPi",
    "JointPlant",
    "LogError",
    "LogWriter",
    "ModelError",
    "LowPass",
    "OuterLaw",
    "PhaseMachine",
    "STEP_COLUMNS",
    "SeriesError",
    "SplitJoint",
    "StateVariableFilter",
    "StiffnessEstimator",
    "TASK_COLUMNS",
    "TfPlant",
    "__version__",
    "contact_losses",
    "identify_arrays",
    "identify_log",
    "joint_loop_plant",
    "load_joint_params",
    "read_model",
    "read_log",
    "riko106_joint_params",
    "ur3_inner",
    "ur3_outer",
    "ur3_polishing",
    "step_metrics_of",
    "step_response",
    "stiffness_change",
    "sweep_step",
]

__version__: str

#: The trace columns of a contact task (``ur3_*``'s ``columns``), in order.
TASK_COLUMNS: Tuple[str, ...]
#: The trace columns of an adaptive run (``stiffness_change``'s ``columns``).
ADAPTIVE_COLUMNS: Tuple[str, ...]
#: The trace columns of a force step (``step_response``).
STEP_COLUMNS: Tuple[str, ...]

class ForcectlError(Exception):
    """Base class of every error raised by forcectl."""

class ConfigError(ForcectlError, ValueError):
    """A configuration value or argument was refused.

    Attributes
    ----------
    block : str
        The block whose configuration was refused, e.g. ``'IncrementalPi'``.
    field : str
        The field or argument, e.g. ``'gain'``.
    axis : int or None
        The axis (channel, or run of a sweep) of a per-axis field.
    value : float
        The offending value.
    rule : str
        The rule it broke, e.g. ``'must be > 0'``.
    """

    block: Any
    field: Any
    axis: Any
    value: Any
    rule: Any

class DesignError(ForcectlError, ArithmeticError):
    """A design computation failed (``kind``: ``'no_convergence'`` or
    ``'not_in_range'``; ``what``, ``lo``, ``hi``: the search; ``degree``: the
    polynomial)."""

    kind: Any
    what: Any
    lo: Any
    hi: Any
    degree: Any

class LogError(ForcectlError, OSError):
    """A log file could not be created, written, opened or decoded (``kind``:
    the step that failed; ``path``: the file)."""

    kind: Any
    path: Any

@final
class ModelError(ForcectlError, ValueError):
    """A robot model or parameter file could not be loaded (``kind``: what
    failed; ``file``: the file); the message names the key and the value."""

    kind: Any
    file: Any

class IdentifyError(ForcectlError, ValueError):
    """The data cannot identify the force loop (``kind``: ``'too_short'``,
    ``'no_excitation'``, ``'saturated'``, ``'no_contact'``, ``'bad_data'``,
    ``'setting'``); the message says what to record instead."""

    kind: Any

class SeriesError(ForcectlError, ValueError):
    """A log lacks what identification needs (``kind``: ``'missing_channel'``,
    ``'not_joined'``, ``'missing_axis'``, ``'empty'``; ``topic``: the missing
    channel); the message names the channel or field to record."""

    kind: Any
    topic: Any

def load_joint_params(path: _PathLike) -> Dict[str, Any]:
    """Reads a Nemec & Zlajpah 1994 joint parameter file (TOML, e.g. ``models/riko106_joint.toml``).

    Returns every value by its name (``force_gain`` rad/N, ``position_gain``
    1/s, ``environment_stiffness`` N/rad, ``period`` s, …) and under
    ``"params"`` the joint model's parameters for :class:`JointPlant`,
    :class:`SplitJoint` and :func:`joint_loop_plant`.

    Raises
    ------
    ModelError
        The file is missing, not TOML, or a value breaks its rule.
    """

@final
class IncrementalPi:
    """The discrete PI force law of Nemec & Zlajpah 1994 eq. 9 on 1 to 6 axes.

    ``q_d(k) = q_d(k-1) + K_f (e(k) - ξ e(k-1))``, ``e = f_d - f`` (N), with
    the output limited in magnitude and rate (the state is the limited
    output: anti-windup).

    Parameters
    ----------
    gain : float or array_like
        ``K_f`` per axis, > 0, output units per N (rad/N for a joint).
    xi : float or array_like
        The PI zero ``ξ`` per axis, in [0, 1] (Nemec & Zlajpah 1994: 0.997).
    max : float or array_like
        Largest ``|q_d|`` per axis (rad or m), >= 0. Default 1.
    max_rate : float or array_like
        Largest ``|dq_d/dt|`` per axis (rad/s or m/s), > 0. Default 10.
    period : float
        Sampling period, s (Nemec & Zlajpah 1994: 0.01).

    Raises
    ------
    ConfigError
        A value breaks its rule; the message names the field, axis and value.
    """

    def __new__(cls,
        gain: _ArrayLike,
        xi: _ArrayLike = ...,
        *,
        max: _ArrayLike = ...,
        max_rate: _ArrayLike = ...,
        period: float = 0.01,
    ) -> "IncrementalPi": ...
    def step(self, error: _ArrayLike) -> _FloatArray:
        """One step with the force error per axis (N); returns ``q_d(k)``."""
    def run(self, errors: npt.ArrayLike) -> _FloatArray:
        """Steps through a series of errors; returns one output row per sample."""
    def set_gain(self, gain: _ArrayLike) -> None:
        """Replaces ``K_f`` bumplessly (output and stored error kept)."""
    def reset(self, output: _ArrayLike = ..., error: _ArrayLike = ...) -> None:
        """Engages bumplessly: as if the last step had seen ``error`` (N) and delivered ``output``."""
    @property
    def axes(self) -> int: ...
    @property
    def output(self) -> _FloatArray:
        """The last output ``q_d(k)``."""
    @property
    def gain(self) -> _FloatArray: ...
    @property
    def xi(self) -> _FloatArray: ...
    @property
    def last_error(self) -> _FloatArray:
        """``e(k-1)``, N."""
    @property
    def period(self) -> float: ...
    @property
    def saturation(self) -> List[str]:
        """Per axis: ``'none'``, ``'high'`` or ``'low'`` (which limit held the last output)."""
    def __reduce__(self) -> Tuple[Any, Tuple[()], Tuple[List[float], List[float]]]:
        """Pickles as the constructor with the law's gain, zero and limits, and
        its state ``(q_d(k-1), e(k-1))``: the copy steps as the original, bit
        for bit (the saturation flags of the last step start clear)."""
        ...
    def __setstate__(self, state: Tuple[_ArrayLike, _ArrayLike]) -> None:
        """Restores ``(q_d(k-1), e(k-1))`` with :meth:`reset`."""

@final
class OuterLaw:
    """The general outer force law of Pérez-Ubeda et al. 2020 Table 1 on 1 to 6 axes:
    ``u = K_p e + K_d de/dt + K_i ∫e dt − K_v ẋ + K_ff f_d``.

    P, PD, PV, PI, PID, PIV and P+FF are this law with some gains zero.
    Backward-difference derivative, backward-Euler integral bounded by
    ``integral_max`` with conditional integration, magnitude and rate limits.

    Parameters
    ----------
    kp, kd, ki, kv, kff : float or array_like
        Gains per axis, >= 0: u per N, u per N/s, u per N s, u per unit of
        velocity, u per N (u: m for a position inner loop, m/s for a
        velocity one).
    max, max_rate : float or array_like
        Largest ``|u|`` and ``|du/dt|`` per axis.
    period : float
        Sampling period, s.
    integral_max : float or array_like, optional
        Bound of ``|K_i ∫e dt|`` (default: ``max``).
    transfer_time_constant : float
        Time constant (s) with which the offset of a bumpless switch fades.
    """

    def __new__(cls,
        *,
        kp: _ArrayLike = ...,
        kd: _ArrayLike = ...,
        ki: _ArrayLike = ...,
        kv: _ArrayLike = ...,
        kff: _ArrayLike = ...,
        max: _ArrayLike = ...,
        max_rate: _ArrayLike = ...,
        period: float = 0.002,
        integral_max: Optional[_ArrayLike] = None,
        transfer_time_constant: float = 0.1,
    ) -> "OuterLaw": ...
    def step(self, force_ref: _ArrayLike, force: _ArrayLike, velocity: _ArrayLike = ...) -> _FloatArray:
        """One step with the reference and measured force (N) and the velocity; returns ``u(k)``."""
    def run(self, force_ref: npt.ArrayLike, force: npt.ArrayLike, velocity: Optional[npt.ArrayLike] = None) -> _FloatArray:
        """Steps through a series (``force_ref`` and ``velocity`` may be constant)."""
    def set_gains(
        self,
        *,
        kp: Optional[_ArrayLike] = None,
        kd: Optional[_ArrayLike] = None,
        ki: Optional[_ArrayLike] = None,
        kv: Optional[_ArrayLike] = None,
        kff: Optional[_ArrayLike] = None,
    ) -> None:
        """Replaces the given gains bumplessly; the others keep their values."""
    def engage(self, command: _ArrayLike, force_ref: _ArrayLike, force: _ArrayLike, velocity: _ArrayLike = ...) -> _FloatArray:
        """Takes over the robot's current command bumplessly; returns ``u(k)`` (= ``command``)."""
    def reset(self) -> None: ...
    @property
    def axes(self) -> int: ...
    @property
    def output(self) -> _FloatArray: ...
    @property
    def integral(self) -> _FloatArray:
        """The integral term ``K_i ∫e dt`` (units of u)."""
    @property
    def transfer_offset(self) -> _FloatArray: ...
    @property
    def period(self) -> float: ...
    @property
    def saturation(self) -> List[str]: ...
    @property
    def gains(self) -> Dict[str, _FloatArray]: ...
    def __reduce__(self) -> Tuple[Any, Tuple[()], None]:
        """Pickles as the constructor with the configuration in force. Only a
        law at rest pickles (made or :meth:`reset`, not stepped or engaged
        since); the copy then steps as the original, bit for bit.

        Raises
        ------
        TypeError
            The law has stepped: its stored signals cannot be restored.
        """
        ...

@final
class LowPass:
    """The anti-alias low-pass ``a/(s+a)`` by Tustin on 1 to 6 channels.

    Parameters
    ----------
    pole : float
        ``a``, rad/s (Nemec & Zlajpah 1994: 50).
    period : float
        Sampling period, s.
    channels : int
        Number of channels.
    """

    def __new__(cls, pole: float = 50.0, period: float = 0.01, *, channels: int = 1) -> "LowPass": ...
    def step(self, u: _ArrayLike) -> _FloatArray: ...
    def run(self, u: npt.ArrayLike) -> _FloatArray: ...
    def reset(self, value: _ArrayLike = ...) -> None: ...
    @property
    def output(self) -> _FloatArray: ...
    @property
    def channels(self) -> int: ...
    @property
    def coefficients(self) -> Tuple[float, float]:
        """``(K, p)`` of ``y(k) = p y(k-1) + K (u(k) + u(k-1))``."""
    def __reduce__(self) -> Tuple[Any, Tuple[()], Optional[List[float]]]:
        """Pickles as the constructor with the pole, period and channel count
        it was made with, and the value of the last :meth:`reset`. Only a
        filter at rest pickles (made or :meth:`reset`, not stepped since);
        the copy then filters as the original, bit for bit.

        Raises
        ------
        TypeError
            The filter has stepped: its last input has no setter.
        """
        ...
    def __setstate__(self, state: Optional[_ArrayLike]) -> None:
        """Repeats the pickled :meth:`reset`."""

@final
class StateVariableFilter:
    """The state-variable filter ``s/(b s + 1)`` of Nemec & Zlajpah 1994 eq. 16 by Tustin:
    a derivative band-limited at ``1/b`` rad/s (output: input units per s).

    Parameters
    ----------
    time_constant : float
        ``b``, s (> ``period``/2).
    period : float
        Sampling period, s.
    channels : int
        Number of channels.
    """

    def __new__(cls, time_constant: float = 0.05, period: float = 0.01, *, channels: int = 1) -> "StateVariableFilter": ...
    def step(self, u: _ArrayLike) -> _FloatArray: ...
    def run(self, u: npt.ArrayLike) -> _FloatArray: ...
    def reset(self, value: _ArrayLike = ...) -> None: ...
    @property
    def output(self) -> _FloatArray: ...
    @property
    def channels(self) -> int: ...
    @property
    def coefficients(self) -> Tuple[float, float]:
        """``(g, p)`` of ``y(k) = p y(k-1) + g (u(k) - u(k-1))``."""
    def __reduce__(self) -> Tuple[Any, Tuple[()], Optional[List[float]]]:
        """Pickles as the constructor with the time constant, period and
        channel count it was made with, and the value of the last
        :meth:`reset`. Only a filter at rest pickles (made or :meth:`reset`,
        not stepped since); the copy then differentiates as the original, bit
        for bit.

        Raises
        ------
        TypeError
            The filter has stepped: its last input has no setter.
        """
        ...
    def __setstate__(self, state: Optional[_ArrayLike]) -> None:
        """Repeats the pickled :meth:`reset`."""

@final
class StiffnessEstimator:
    """RLS estimate of the sensor + environment stiffness ``K_se`` per axis
    from state-variable-filtered derivatives, ``dF_f = K_se dx_f`` (Nemec & Zlajpah 1994
    §2.3, eq. 16).

    Parameters
    ----------
    nominal : float or array_like
        Nominal stiffness, N/rad (or N/m): the initial estimate and the centre
        of the default bounds ``[nominal/20, 20 nominal]``.
    velocity_threshold : float or array_like
        Update only while ``|dx_f|`` exceeds this, rad/s; also scales the
        default covariances.
    period, filter_time_constant : float, optional
        Sampling period and ``b`` of the filter, s (defaults 0.01, 0.05).
    forgetting : float, optional
        The constant forgetting factor λ in (0, 1] (default 0.995); with
        ``sigma0``, the lower clamp λ_min of the variable factor (default 0.5).
    sigma0 : float or array_like, optional
        Enables the variable forgetting factor of Fortescue et al. (1981) with
        this Σ0 per axis, (N/s)².
    initial_estimate, estimate_min, estimate_max : float or array_like, optional
        N/rad.
    initial_covariance, covariance_min, covariance_max : float or array_like, optional
        (s/rad)².
    min_updates : int, optional
        Updates before an estimate counts as data (default 10).
    armed : bool
        Start armed (updating); the controller arms it after ``CALIBRATE FS``.
    """

    def __new__(cls,
        nominal: _ArrayLike,
        velocity_threshold: _ArrayLike,
        *,
        period: Optional[float] = None,
        filter_time_constant: Optional[float] = None,
        forgetting: Optional[float] = None,
        sigma0: Optional[_ArrayLike] = None,
        initial_estimate: Optional[_ArrayLike] = None,
        estimate_min: Optional[_ArrayLike] = None,
        estimate_max: Optional[_ArrayLike] = None,
        initial_covariance: Optional[_ArrayLike] = None,
        covariance_min: Optional[_ArrayLike] = None,
        covariance_max: Optional[_ArrayLike] = None,
        min_updates: Optional[int] = None,
        armed: bool = True,
    ) -> "StiffnessEstimator": ...
    def step(self, force: _ArrayLike, position: _ArrayLike, in_contact: Union[bool, npt.ArrayLike] = ...) -> _FloatArray:
        """One sample of contact force (N) and position (rad); returns the estimate (N/rad)."""
    def run(
        self, force: npt.ArrayLike, position: npt.ArrayLike, in_contact: Union[bool, npt.ArrayLike, None] = None
    ) -> _FloatArray:
        """Steps through series; returns the estimate after every sample."""
    def arm(self) -> None: ...
    def disarm(self) -> None: ...
    def reset(self) -> None: ...
    @property
    def armed(self) -> bool: ...
    @property
    def axes(self) -> int: ...
    @property
    def estimate(self) -> _FloatArray: ...
    @property
    def covariance(self) -> _FloatArray: ...
    @property
    def forgetting_factor(self) -> _FloatArray: ...
    @property
    def updating(self) -> List[bool]: ...
    @property
    def update_count(self) -> List[int]: ...
    @property
    def has_data(self) -> List[bool]: ...
    def __reduce__(self) -> Tuple[Any, Tuple[()], Optional[bool]]:
        """Pickles as the constructor with the estimator's configuration (its
        period, filter, forgetting, bounds, initial values, excitation
        threshold, ``min_updates``) and arming; a reset estimator is reset
        again. Only an estimator at rest pickles (made or :meth:`reset`, not
        stepped since); the copy then estimates as the original, bit for bit.

        Raises
        ------
        TypeError
            The estimator has stepped: its filters and RLS state have no setter.
        """
        ...
    def __setstate__(self, state: Optional[bool]) -> None:
        """Repeats the pickled :meth:`reset`."""

@final
class AdaptiveGain:
    """The direct model-reference gain of Nemec & Zlajpah 1994 eq. 17–18:
    ``K_f = clamp(K_0 / K̂_se, gain_min, gain_max)``, ``initial_gain`` until
    the estimate is data.

    Parameters
    ----------
    k0 : float or array_like
        Reference loop gain ``K_0 = K_f,design K_se,nominal`` (Nemec & Zlajpah 1994: 21).
    gain_min, gain_max, initial_gain : float or array_like
        rad/N.
    """

    def __new__(cls, k0: _ArrayLike, gain_min: _ArrayLike, gain_max: _ArrayLike, initial_gain: _ArrayLike) -> "AdaptiveGain": ...
    def step(self, estimate: _ArrayLike, has_data: Union[bool, npt.ArrayLike] = ...) -> _FloatArray:
        """The gain (rad/N) for the stiffness estimate (N/rad)."""
    def run(self, estimates: npt.ArrayLike, has_data: Union[bool, npt.ArrayLike, None] = None) -> _FloatArray: ...
    def reset(self) -> None: ...
    @property
    def axes(self) -> int: ...
    @property
    def gain(self) -> _FloatArray: ...
    @property
    def saturated(self) -> List[bool]: ...
    def __reduce__(self) -> Tuple[Any, Tuple[()], None]:
        """Pickles as the constructor with the configuration (``K_0``, the
        clamps, the initial gain). Only a gain at rest pickles (made or
        :meth:`reset`, not stepped since); the copy then steps as the
        original, bit for bit.

        Raises
        ------
        TypeError
            The gain has stepped: its last gain and flags have no setter.
        """
        ...

@final
class ForceController:
    """One main tick of a position-based force controller (Nemec & Zlajpah 1994 §2–3,
    Pérez-Ubeda et al. 2020 Fig. 1), on 1 to 6 task axes with one sensor channel per axis:

    raw sensor → conditioning (bias, tool gravity, deadband, saturation,
    faults) → FSEL routing → the force law (optionally behind the adaptive
    gain ``K_f = K_0 / K̂_se``) → ``y_d = S x_f + (I − S) x_p`` (Nemec & Zlajpah 1994
    eq. 1) → guard (speed on force axes, deviation on position axes, force
    stop) → command.

    A faulted sensor sample never reaches the law: the tick holds the last
    command and :attr:`fault` says why.

    Parameters
    ----------
    law : IncrementalPi or OuterLaw
        The force law (copied, with its state); its axis count is the
        controller's, its period the guard's.
    range : float or array_like
        Sensor range per channel, N (or N m), > 0: a reading beyond it is a fault.
    max_speed : float or array_like
        Largest command speed on force axes, units of the law's output per s, > 0.
    max_deviation : float or array_like
        Largest ``|command − path|`` on position axes, > 0.
    estimator, gain : StiffnessEstimator and AdaptiveGain, optional
        Both, for the adaptive gain of Nemec & Zlajpah 1994 §2.3 (their configurations are
        used; the estimator's arming is kept).
    selection : sequence of int, optional
        FSEL per axis: 0 position controlled, ``±c`` force controlled on
        sensor channel ``c`` (1-based, the sign reverses it). Default: axis
        ``i`` on channel ``i + 1``.
    saturation : float or array_like, optional
        Readings are clipped to ``±saturation``, N, <= range. Default: ``range``.
    deadband : float or array_like
        Readings within ``±deadband`` read zero, N, >= 0.
    bias : float or array_like
        Subtracted from the raw reading, N.
    stuck_samples : int
        This many identical readings in a row are a fault (0: off, else >= 2).
    max_force : float or array_like, optional
        Force stop, N, > 0 (latched; :meth:`clear_fault`). Default: ``saturation``.
    contact_threshold : float or array_like
        A force axis is in contact while ``|f|`` exceeds it, N (Pérez-Ubeda et al. 2020: 1 N).

    Raises
    ------
    ConfigError
        A value breaks its rule; the message names the block, field, axis and value.
    TypeError
        ``law`` is not a force law, or only one of ``estimator`` and ``gain`` is given.
    """

    def __new__(cls,
        law: Union[IncrementalPi, OuterLaw],
        *,
        range: _ArrayLike,
        max_speed: _ArrayLike,
        max_deviation: _ArrayLike,
        estimator: Optional[StiffnessEstimator] = None,
        gain: Optional[AdaptiveGain] = None,
        selection: Optional[List[int]] = None,
        saturation: Optional[_ArrayLike] = None,
        deadband: _ArrayLike = ...,
        bias: _ArrayLike = ...,
        stuck_samples: int = 0,
        max_force: Optional[_ArrayLike] = None,
        contact_threshold: _ArrayLike = ...,
    ) -> "ForceController": ...
    def step(
        self,
        raw: _ArrayLike,
        force_ref: _ArrayLike,
        *,
        path: _ArrayLike = ...,
        position: _ArrayLike = ...,
        velocity: _ArrayLike = ...,
        gravity: _ArrayLike = ...,
    ) -> _FloatArray:
        """One tick: the raw sensor reading (N), the force reference (N), the
        path ``x_p``, the measured position and velocity, and the tool's
        gravity wrench on the sensor. Returns the command ``y_d``."""
    def run(
        self,
        raw: npt.ArrayLike,
        force_ref: _ArrayLike,
        *,
        path: Optional[npt.ArrayLike] = None,
        position: Optional[npt.ArrayLike] = None,
        velocity: Optional[npt.ArrayLike] = None,
        gravity: Optional[npt.ArrayLike] = None,
    ) -> Frame:
        """Steps through a series (one row of ``raw`` per tick; the others a
        constant or one row per tick). Returns ``command``, ``force``,
        ``contact`` (bool) and ``fault`` (the message, or None) per tick."""
    def engage(
        self,
        command: _ArrayLike,
        raw: _ArrayLike,
        force_ref: _ArrayLike,
        *,
        path: _ArrayLike = ...,
        position: _ArrayLike = ...,
        velocity: _ArrayLike = ...,
        gravity: _ArrayLike = ...,
    ) -> None:
        """Takes over the robot's current ``command`` without a step: the law
        continues from it bumplessly and the guard holds it."""
    def clear_fault(self) -> None:
        """Clears a latched force stop."""
    @property
    def axes(self) -> int: ...
    @property
    def command(self) -> _FloatArray:
        """The last command (held through faults)."""
    @property
    def fault(self) -> Optional[str]:
        """The last tick's fault, or None."""
    @property
    def force(self) -> _FloatArray:
        """The last tick's conditioned force routed to each axis, N (zero on position axes)."""
    @property
    def contact(self) -> List[bool]:
        """Which force axes were in contact at the last tick."""
    @property
    def loop_gain(self) -> _FloatArray:
        """The law's loop gain in use: ``K_f`` of eq. 9 or ``K_p`` of a Table 1 law (adapted, with the adaptive gain)."""
    @property
    def estimate(self) -> Optional[_FloatArray]:
        """The stiffness estimate ``K̂_se``, N/rad (None without the adaptive gain)."""
    @property
    def selection(self) -> List[int]:
        """FSEL per axis."""
    def __reduce__(self) -> Tuple[Any, Tuple[()], None]:
        """Pickles as the constructor with what the controller was built from:
        the law as given (pickled by its own rules: an :class:`IncrementalPi`
        with its state, an :class:`OuterLaw` only at rest), the estimator and
        gain (their configuration and arming) and the configuration the
        controller was validated with. Only a controller that has not stepped
        or engaged pickles; the copy then steps as the original, bit for bit.

        Raises
        ------
        TypeError
            The controller has stepped or engaged (its conditioner, guard and
            law have no setters), or was built from a stepped :class:`OuterLaw`.
        """
        ...

@final
class PhaseMachine:
    """The task-phase state machine of one contact normal (Pérez-Ubeda et al. 2020 §3, §5.3,
    Fig. 5; Nemec & Zlajpah 1994 Fig. 8): ``idle → approach → impact → tracking``, with
    ``lost`` (contact lost: re-approach, law frozen), ``depart`` and ``done``.

    Each tick reads the measured normal force and the force reference and
    tells the task what to do along the normal: the law's gain scale (0:
    freeze the law), the velocity command while the law is not in charge,
    and whether the path along the free axes may advance.

    Parameters
    ----------
    period : float
        The main tick, s, > 0.
    approach_speed : float
        Speed towards the surface in ``approach``, m/s, > 0.
    depart_distance : float
        Distance moved away in ``depart``, m, > 0 (Nemec & Zlajpah 1994 Fig. 8: 0.01).
    contact_threshold : float, optional
        Contact when ``|F|`` exceeds it, N (Pérez-Ubeda et al. 2020 §5.3: 1 N, the default).
    loss_threshold : float, optional
        Contact is lost when ``|F|`` stays below it, N, < contact_threshold (default 0.5).
    loss_ticks : int, optional
        Ticks below ``loss_threshold`` in a row that make a loss, >= 1 (default 3).
    reach_band : float, optional
        Impact ends when ``F >= f_d - reach_band``, N (default 0).
    impact_gain_scale : float, optional
        The law's gain scale during impact, in (0, 1] (default 0.5).
    reapproach_speed : float, optional
        Speed towards the surface in ``lost``, m/s, <= approach_speed (default half of it).
    depart_speed : float, optional
        m/s, > 0 (default ``approach_speed``).

    Raises
    ------
    ConfigError
        A value breaks its rule; the message names the field and the value.
    """

    def __new__(cls,
        period: float,
        approach_speed: float,
        depart_distance: float,
        *,
        contact_threshold: Optional[float] = None,
        loss_threshold: Optional[float] = None,
        loss_ticks: Optional[int] = None,
        reach_band: Optional[float] = None,
        impact_gain_scale: Optional[float] = None,
        reapproach_speed: Optional[float] = None,
        depart_speed: Optional[float] = None,
    ) -> "PhaseMachine": ...
    def step(self, force: float, force_ref: float = 0.0, command: Optional[str] = None) -> str:
        """One tick with the normal force (N, positive pressing), the force
        reference and the task's command (``'approach'``, ``'depart'``,
        ``'abort'`` or None). Returns the phase from this tick on."""
    def run(
        self,
        force: Sequence[float],
        force_ref: Union[float, Sequence[float], None] = None,
        commands: Optional[Sequence[Optional[str]]] = None,
    ) -> Frame:
        """Steps through a series. Returns per tick ``phase``, ``gain_scale``,
        ``velocity``, ``path_may_advance``, and ``event``, ``fault`` and
        ``rejected`` (a message, or None)."""
    @property
    def phase(self) -> str: ...
    @property
    def event(self) -> Optional[str]:
        """The last tick's phase change, e.g. ``'approach -> impact (contact force above threshold)'``."""
    @property
    def gain_scale(self) -> float:
        """The last tick's scale of the law's gains; 0 means freeze the law."""
    @property
    def velocity(self) -> float:
        """The last tick's velocity command along the normal, m/s, positive into the surface."""
    @property
    def path_may_advance(self) -> bool: ...
    @property
    def fault(self) -> Optional[str]: ...
    @property
    def rejected(self) -> Optional[str]:
        """A command of the last tick that was not carried out."""
    @property
    def depart_ticks(self) -> int:
        """Ticks a depart takes."""
    def __reduce__(self) -> Tuple[Any, Tuple[()], None]:
        """Pickles as the constructor with the machine's configuration. Only a
        machine that has not stepped pickles (there is no reset); the copy
        then steps as the original, bit for bit.

        Raises
        ------
        TypeError
            The machine has stepped: its phase and counters have no setter.
        """
        ...

@final
class LogWriter:
    """Writes a forcectl MCAP log; ``finish()`` it (or use ``with``).

    Times are ns of simulated (or real) time; per-axis fields take up to 6
    values; units as in the channel schemas (N, N m, m, rad, rad/s, N/rad).
    ``format="ros2"`` writes a ROS 2 bag in MCAP (standard messages, CDR)
    instead of the default JSON messages; ``read_log`` reads both.
    """

    def __new__(
        cls, path: _PathLike, *, chunk_bytes: int = ..., format: Literal["json", "ros2"] = ...
    ) -> "LogWriter": ...
    def write_force(
        self,
        time_ns: int,
        measured: _ArrayLike,
        reference: _ArrayLike = ...,
        conditioned: _ArrayLike = ...,
        sensor_fault: bool = False,
    ) -> None: ...
    def write_pose(
        self,
        time_ns: int,
        position: _ArrayLike,
        orientation: _ArrayLike = ...,
        setpoint: _ArrayLike = ...,
        commanded: _ArrayLike = ...,
    ) -> None: ...
    def write_joints(
        self,
        time_ns: int,
        q: _ArrayLike,
        q_d: _ArrayLike = ...,
        theta: _ArrayLike = ...,
        dq: _ArrayLike = ...,
        dtheta: _ArrayLike = ...,
    ) -> None: ...
    def write_controller(
        self,
        time_ns: int,
        *,
        u: _ArrayLike = ...,
        force_error: _ArrayLike = ...,
        k_se: _ArrayLike = ...,
        k_se_cov: _ArrayLike = ...,
        k_f: _ArrayLike = ...,
        forgetting_factor: float = 1.0,
        estimator_updating: bool = False,
        guard_fault: bool = False,
        sensor_fault: bool = False,
    ) -> None: ...
    def write_event(self, time_ns: int, kind: str, text: str) -> None:
        """``kind``: ``'phase'``, ``'fault'`` or ``'message'``."""
    def finish(self) -> Dict[str, int]:
        """Closes the file; returns the message count per topic."""
    @property
    def path(self) -> str: ...
    def __enter__(self) -> "LogWriter": ...
    def __exit__(self, *_exc: Union[type[BaseException], BaseException, TracebackType, None]) -> bool: ...

def read_log(path: _PathLike) -> Dict[str, Any]:
    """A log's channels as dicts of arrays (use :func:`forcectl.read_log`)."""

@final
class TfPlant:
    """A stable discrete SISO plant ``G(z) = num(z⁻¹)/den(z⁻¹)`` stepped once
    per period (transposed direct form II).

    Parameters
    ----------
    num, den : array_like
        Coefficients in ascending powers of ``z⁻¹`` (``den[0] != 0``).
    period : float
        Sampling period, s.
    """

    def __new__(cls, num: npt.ArrayLike, den: npt.ArrayLike, period: float = 0.01) -> "TfPlant": ...
    @staticmethod
    def riko106() -> "TfPlant":
        """Nemec & Zlajpah's printed reduced ``G(z)`` at 10 ms (from ``q_d`` to the filtered position, rad/rad)."""
    def step(self, u: float) -> float:
        """One period: takes ``u(k)``, returns ``y(k)``."""
    def run(self, u: npt.ArrayLike) -> _FloatArray: ...
    def reset_steady(self, u: float = 0.0) -> None:
        """Steady state for the constant input ``u`` (0: at rest)."""
    def delayed(self, samples: int) -> "TfPlant":
        """The same plant followed by ``z⁻ᵈ``."""
    def poles(self) -> _ComplexArray: ...
    @property
    def num(self) -> _FloatArray:
        """Normalised numerator (``den[0] = 1``, equal lengths)."""
    @property
    def den(self) -> _FloatArray: ...
    @property
    def period(self) -> float: ...
    @property
    def dc_gain(self) -> float: ...
    @property
    def output(self) -> float: ...
    @property
    def last_output(self) -> float: ...
    @property
    def strictly_proper(self) -> bool: ...
    def __reduce__(self) -> Tuple[Any, Tuple[()], None]:
        """Pickles as ``TfPlant(num=..., den=..., period=...)``; the copy starts at rest."""
        ...

@final
class JointPlant:
    """Nemec & Zlajpah's continuous joint (motor, gear, velocity PI, position loop;
    eq. 5–8) integrated exactly (ZOH) at a fine step.

    Parameters
    ----------
    step : float
        Integration step, s.
    position_loop : str
        ``'analog'`` or ``'sampled'`` (the axis CPU: each ``command`` is one tick).
    params : dict, optional
        Overrides of :func:`riko106_joint_params` (``k_p``, ``k_ff``, …, ``n``).
    """

    def __new__(cls, *, step: float = 1e-4, position_loop: str = "analog", params: Optional[Dict[str, float]] = None) -> "JointPlant": ...
    def command(self, q_ref: float, qdot_ref: float = 0.0) -> None:
        """Sets the position command, rad (and its rate, rad/s)."""
    def step(self, f_ext: float = 0.0) -> None:
        """One fine step with the joint force ``f_ext`` (N, along +q)."""
    def reset(self, q: float = 0.0, f_ext: float = 0.0) -> None: ...
    @property
    def position(self) -> float: ...
    @property
    def velocity(self) -> float: ...
    @property
    def state(self) -> Tuple[float, float, float]:
        """``(q, ω, z)``: rad, motor rad/s, velocity-PI integrator V s."""
    @property
    def params(self) -> Dict[str, float]: ...
    def __reduce__(self) -> Tuple[Any, Tuple[()], Optional[Tuple[float, float]]]:
        """Pickles as the constructor with the plant's parameters, step and
        position loop, and the last :meth:`reset` ``(q, f_ext)``, which the
        copy repeats. Only a plant at rest pickles (made or :meth:`reset`, not
        commanded or stepped since); the copy then runs as the original, bit
        for bit.

        Raises
        ------
        TypeError
            The plant has been commanded or stepped: its state has no setter.
        """
        ...
    def __setstate__(self, state: Optional[Tuple[float, float]]) -> None:
        """Repeats the pickled :meth:`reset`."""

@final
class SplitJoint:
    """The joint model under the split timing of Nemec & Zlajpah 1994 §3, as a scenario plant.

    Parameters
    ----------
    params : dict, optional
        Joint parameter overrides.
    plant_step, main_period, axis_period : float
        s (Nemec & Zlajpah 1994: 0.1 ms, 10 ms, 1.6 ms).
    exchange_delay : int
        Main ticks in the exchange (Nemec & Zlajpah 1994: 1, i.e. 20 ms of loop delay).
    antialias_pole : float
        rad/s.
    """

    def __new__(cls,
        *,
        params: Optional[Dict[str, float]] = None,
        plant_step: float = 1e-4,
        main_period: float = 0.01,
        axis_period: float = 0.0016,
        exchange_delay: int = 1,
        antialias_pole: float = 50.0,
    ) -> "SplitJoint": ...
    @property
    def params(self) -> Dict[str, float]: ...
    @property
    def main_period(self) -> float: ...
    def __reduce__(self) -> Tuple[Any, Tuple[()], None]:
        """Pickles as the constructor with the joint parameters and timing
        (for sweeps on a Dask cluster); the copy's runs are the original's, bit for bit."""
        ...

@final
class ForceLoop:
    """The force loop ``K_f · K_f(1-ξz⁻¹)/(1-z⁻¹) · G(z) · K_se`` with unity
    negative feedback (Nemec & Zlajpah 1994 eq. 9), for discrete root-locus design (Fig. 2).

    Parameters
    ----------
    plant : TfPlant, optional
        ``G(z)`` (default: Nemec & Zlajpah's printed one).
    stiffness : float
        ``K_se``, N/rad.
    xi : float
        The PI zero.
    """

    def __new__(cls, plant: Optional[TfPlant] = None, *, stiffness: float = 350.0, xi: float = 0.997) -> "ForceLoop": ...
    def poles(self, gain: float) -> _ComplexArray:
        """Closed-loop poles at ``K_f = gain`` (rad/N), by decreasing modulus."""
    def root_locus(self, gains: npt.ArrayLike) -> _ComplexArray:
        """``(len(gains), order)`` closed-loop poles."""
    def characteristic(self, gain: float) -> _FloatArray:
        """``(1 - z⁻¹) D + K_f K_se (1 - ξ z⁻¹) N`` in ascending powers of ``z⁻¹``."""
    def dominant_damping(self, gain: float) -> float: ...
    def dominant_pair(self, gain: float) -> Optional[complex]: ...
    def critical_gain(self, *, lo: float = 1e-10, hi: float = 1e3, points: int = 3000, rel_tol: float = 1e-10) -> float:
        """The smallest ``K_f`` (rad/N) at which a pole reaches the unit circle."""
    def gain_for_damping(
        self, zeta: float = 0.5, *, lo: float = 1e-10, hi: float = 1e3, points: int = 3000, rel_tol: float = 1e-10
    ) -> float:
        """The smallest ``K_f`` (rad/N) at which the dominant damping falls to ``zeta``."""
    @property
    def plant(self) -> TfPlant: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def xi(self) -> float: ...
    @property
    def period(self) -> float: ...
    def __reduce__(self) -> Tuple[Any, Tuple[()], None]:
        """Pickles as the constructor with the plant ``G(z)``, ``K_se`` and
        ``ξ``; the loop has no state, so the copy's poles and gains are the
        original's, bit for bit."""
        ...

def riko106_joint_params() -> Dict[str, float]:
    """Nemec & Zlajpah's joint parameter table (read as documented in ``forcectl-sim``)."""

def joint_loop_plant(
    *,
    params: Optional[Dict[str, float]] = None,
    antialias_pole: float = 50.0,
    period: float = 0.01,
    delay: float = 0.02,
    contact_stiffness: float = 350.0,
) -> TfPlant:
    """The force-loop plant of the joint model: ``z⁻ᵈ ZOH{a/(s+a) G1/(1 + K_se G2)}``."""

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
) -> Dict[str, Any]:
    """The force step's trace columns and metrics (use :func:`forcectl.step_response`)."""

def step_metrics_of(
    t: npt.ArrayLike, y: npt.ArrayLike, *, target: float, initial: float = 0.0, t0: float = 0.0, band: float = 0.02
) -> Dict[str, float]: ...
def contact_losses(flags: npt.ArrayLike) -> int:
    """In-contact → out-of-contact transitions after the first contact."""

def stiffness_change(
    factor: float, *, plant: str = "printed", test_step: bool = False, nominal: bool = False, xi: Optional[float] = None
) -> Dict[str, Any]:
    """Nemec & Zlajpah 1994 Fig. 5–6's runs: per run ``columns``, ``loss_times``, ``max_force``,
    ``metrics``; and ``design``, ``protocol`` (use :func:`forcectl.stiffness_change`)."""

@final
class ElasticArm:
    """Pérez-Ubeda et al.'s six-joint elastic arm (eq. 1–2): link side ``q`` and motor
    side ``θ`` coupled by the joint springs, constant diagonal link inertia
    ``diag M(q)`` at the construction pose, no gravity (the robot
    controller compensates it), integrated exactly (ZOH) at the fine step.

    Parameters
    ----------
    urdf, params : path, optional
        The URDF and the parameter file (TOML). Default: Pérez-Ubeda et al.'s UR3,
        ``models/ur3.urdf`` and ``models/ur3.toml``, built into the module
        (either can be replaced alone).
    base, tip : str
        The chain's first and last link.
    q : array_like of 6 floats, optional
        The pose, rad, at which ``M`` is evaluated and the arm starts at rest
        (default: near the middle of Pérez-Ubeda et al.'s polishing stroke).
    step : float
        The fine step, s (default 50 µs).
    surface_z : float, optional
        A level plate under the tool at this height, m (base frame): the ball
        tool of radius ``tool_radius`` (m) touches it with the contact model of
        ``material`` (``'polymer'``, ``'aluminium'``); ``None``: no contact.

    Raises
    ------
    ModelError
        A model file could not be loaded.
    ConfigError
        A value is refused (a vector of other than 6 values, a step of 0).
    """

    def __new__(
        cls,
        urdf: Optional[_PathLike] = None,
        params: Optional[_PathLike] = None,
        *,
        base: str = "base_link",
        tip: str = "tool0",
        q: Optional[npt.ArrayLike] = None,
        step: float = 5e-5,
        surface_z: Optional[float] = None,
        material: str = "polymer",
        tool_radius: float = 0.005,
    ) -> "ElasticArm": ...
    def rest_at(self, q: npt.ArrayLike) -> None:
        """At rest at ``q`` (rad) with unloaded springs (``θ = q``) and the clock at 0."""
    def set_state(
        self,
        q: npt.ArrayLike,
        theta: npt.ArrayLike,
        qdot: Optional[npt.ArrayLike] = None,
        thetadot: Optional[npt.ArrayLike] = None,
    ) -> None:
        """Sets link and motor positions (rad) and velocities (rad/s; default 0)."""
    def step(
        self,
        tau: Optional[npt.ArrayLike] = None,
        *,
        tau_ext: Optional[npt.ArrayLike] = None,
        wrench: Optional[npt.ArrayLike] = None,
        steps: int = 1,
    ) -> None:
        """``steps`` fine steps with the motor torques ``tau`` (N m, joint side),
        the external joint torques ``tau_ext`` (N m) and the wrench ``wrench``
        on the tool (``[f; m]``, N and N m at the TCP, base frame; mapped by
        ``J(q)ᵀ`` every step) held, plus the plate's contact wrench."""
    @property
    def link_position(self) -> _FloatArray:
        """``q`` (link encoders), rad."""
    @property
    def motor_position(self) -> _FloatArray:
        """``θ`` (motor encoders, referred to the joint), rad."""
    @property
    def link_velocity(self) -> _FloatArray:
        """``q̇``, rad/s."""
    @property
    def motor_velocity(self) -> _FloatArray:
        """``θ̇``, rad/s."""
    @property
    def spring_torque(self) -> _FloatArray:
        """``K (θ − q)``, N m."""
    @property
    def contact_wrench(self) -> _FloatArray:
        """The plate's wrench on the tool at the present state, ``[f; m]`` (N, N m; base frame)."""
    @property
    def tcp_pose(self) -> _FloatArray:
        """The TCP pose as a 4×4 homogeneous matrix (m)."""
    @property
    def tcp_twist(self) -> _FloatArray:
        """``J(q) q̇``: m/s, then rad/s (base frame)."""
    @property
    def jacobian(self) -> _FloatArray:
        """The geometric Jacobian at ``q``, 6×6."""
    @property
    def energy(self) -> float:
        """Kinetic plus spring energy, J."""
    @property
    def time(self) -> float:
        """Simulated time since the last ``rest_at``, s."""
    @property
    def step_size(self) -> float:
        """The fine step, s."""
    @property
    def stiffness(self) -> _FloatArray:
        """``K``, N m/rad."""
    @property
    def damping(self) -> _FloatArray:
        """``D``, N m s/rad."""
    @property
    def link_inertia(self) -> _FloatArray:
        """``M``, kg m²."""
    @property
    def motor_inertia(self) -> _FloatArray:
        """``B``, kg m²."""
    @property
    def link_friction(self) -> _FloatArray:
        """``F_q``, N m s/rad."""
    @property
    def motor_friction(self) -> _FloatArray:
        """``F_θ``, N m s/rad."""
    def __reduce__(self) -> Tuple[Any, Tuple[()], List[List[float]]]:
        """Pickles as the constructor with the model it was made from (the
        URDF and parameter files by path, read again where the copy is
        unpickled), the working pose, step and surface, and the state
        ``(q, θ, q̇, θ̇)``, which the copy sets with :meth:`set_state`. Only an
        arm whose clock reads 0 pickles (made or :meth:`rest_at`, then
        :meth:`set_state`, but not stepped); the copy then steps as the
        original, bit for bit.

        Raises
        ------
        TypeError
            The arm has stepped: its clock has no setter.
        """
        ...
    def __setstate__(self, state: Sequence[_ArrayLike]) -> None:
        """Restores ``(q, θ, q̇, θ̇)`` with :meth:`set_state`."""

def ur3_inner(
    *,
    protocol: str = "quick",
    stroke: Optional[Tuple[float, float, float]] = None,
    plate_height: float = 0.0,
    kp_position: Optional[float] = None,
    kp_velocity: Optional[float] = None,
    force_ref: Optional[float] = None,
    segments: Optional[int] = None,
) -> List[Dict[str, Any]]:
    """Pérez-Ubeda et al. 2020 §6.1's runs (use :func:`forcectl.ur3.inner_loops`)."""

def ur3_outer(
    *,
    protocol: str = "quick",
    stroke: Optional[Tuple[float, float, float]] = None,
    material: str = "polymer",
    force_ref: Optional[float] = None,
) -> List[Dict[str, Any]]:
    """Pérez-Ubeda et al. 2020 §6.2's runs (use :func:`forcectl.ur3.outer_laws`)."""

def ur3_polishing(
    *,
    protocol: str = "quick",
    stroke: Optional[Tuple[float, float, float]] = None,
    forces: Optional[Tuple[float, float]] = None,
    uncontrolled_force: Optional[float] = None,
    height: Optional[float] = None,
    slope: Optional[float] = None,
) -> List[Dict[str, Any]]:
    """Pérez-Ubeda et al. 2020 §6.3's runs (use :func:`forcectl.ur3.polishing`)."""

def sweep_step(
    plant: Union[TfPlant, SplitJoint, None] = None,
    *,
    gain: _ArrayLike = ...,
    stiffness: _ArrayLike = ...,
    xi: _ArrayLike = ...,
    force_ref: _ArrayLike = ...,
    max_command: _ArrayLike = ...,
    max_rate: _ArrayLike = ...,
    duration: float = 3.0,
    band: float = 0.02,
    threads: int = 0,
    traces: bool = True,
    metrics: bool = True,
    progress: Optional[Callable[[int, int], object]] = None,
    interval: float = 0.05,
    out: Optional[npt.NDArray[np.floating[Any]]] = None,
    single: bool = False,
) -> Dict[str, Any]:
    """The batched sweep on flat per-run arrays (use :func:`forcectl.sweep`)."""

def identify_arrays(
    u: Sequence[float],
    y: Sequence[float],
    *,
    period: float,
    orders: Optional[Tuple[int, int, int]] = None,
    max_order: int = 4,
    max_delay: int = 10,
    validation_fraction: float = 0.3,
    offset: bool = True,
    method: str = "output-error",
    contact_force: float = 0.5,
) -> Dict[str, Any]:
    """Identifies the ARX model from command ``u`` to force ``y`` sampled every ``period`` s
    (forcectl_sim::identify); with ``orders = (d, na, nb)`` fits that candidate alone."""
    ...

def identify_log(
    path: _PathLike,
    *,
    axis: Optional[int] = None,
    max_order: int = 4,
    max_delay: int = 10,
    validation_fraction: float = 0.3,
    offset: bool = True,
    method: str = "output-error",
    contact_force: float = 0.5,
) -> Dict[str, Any]:
    """Identifies from a forcectl MCAP log: /controller u and /force of one axis, in the
    excitation window; the dict also holds the series and ``k_se``."""
    ...

def read_model(path: _PathLike) -> Dict[str, Any]:
    """Reads a model file written by ``forcectl identify --model``."""
    ...
