"""Parameter sweeps of the force step, run in Rust on all cores.

``sweep()`` expands the swept parameters into a grid (or broadcasts them
together), hands the flat list of runs to the Rust engine
(``forcectl_sim::sweep``: 16 runs per instruction stream, batches spread
over threads, the GIL released) and reshapes the results.
"""

from __future__ import annotations

import sys
import time
from typing import Any, Callable, Dict, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _forcectl
from ._forcectl import SplitJoint, TfPlant
from ._frame import Frame

__all__ = ["SweepResult", "sweep", "PARAMETERS"]

#: The parameters of the force step that a sweep can vary, with their defaults (Nemec & Zlajpah 1994).
PARAMETERS: Dict[str, float] = {
    "gain": 0.06,
    "stiffness": 350.0,
    "xi": 0.997,
    "force_ref": 70.0,
    "max_command": 100.0,
    "max_rate": 1e4,
}

#: The metrics of every run.
METRICS = ("rise_time", "overshoot_pct", "settling_time", "steady_state_error", "peak", "max_force", "contact_losses")

#: Units of the parameters and metrics (``SweepResult.to_xarray`` attributes).
UNITS: Dict[str, str] = {
    "gain": "rad/N",
    "stiffness": "N/rad",
    "xi": "1",
    "force_ref": "N",
    "max_command": "rad",
    "max_rate": "rad/s",
    "rise_time": "s",
    "overshoot_pct": "%",
    "settling_time": "s",
    "steady_state_error": "N",
    "peak": "N",
    "max_force": "N",
    "contact_losses": "1",
}


class _Bar:
    """A text progress bar on stderr."""

    def __init__(self, stream: Any) -> None:
        self.stream = stream
        self.start = time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        frac = done / total if total else 1.0
        width = 30
        filled = int(round(frac * width))
        elapsed = time.perf_counter() - self.start
        self.stream.write(f"\rsweep [{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs {elapsed:6.2f} s")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


class SweepResult:
    """Results of a sweep, shaped like its grid.

    Attributes
    ----------
    axes : dict of str to ndarray
        The swept parameters, in grid order, with their values (one grid axis each).
    shape : tuple of int
        The grid's shape (one entry per swept parameter; ``(runs,)`` without a grid).
    params : dict of str to ndarray
        Every parameter's value per run, shaped ``shape``.
    time : ndarray
        Sample times, s.
    force : ndarray or None
        The force the law sees, N, shaped ``shape + (samples,)``, ``float64``
        or (with ``dtype=numpy.float32``) ``float32``; ``None`` if the sweep
        ran with ``traces=False``; a lazy ``dask.array`` over the store with
        ``traces="zarr://PATH"``, or over the cluster's chunks with ``lazy=True``.
    metrics : Frame or None
        One array of shape ``shape`` per metric: ``rise_time`` (s),
        ``overshoot_pct`` (%), ``settling_time`` (s), ``steady_state_error``
        (N), ``peak`` (N), ``max_force`` (N), ``contact_losses`` (count); NaN
        where not reached. ``None`` with ``metrics=False``. ``dask.array``
        arrays with ``lazy=True``.
    """

    def __init__(
        self,
        axes: Dict[str, npt.NDArray[np.float64]],
        shape: Tuple[int, ...],
        params: Dict[str, npt.NDArray[np.float64]],
        raw: Dict[str, Any],
    ) -> None:
        self.axes = axes
        self.shape = shape
        self.params = params
        samples = int(raw["samples"])
        self.period: float = float(raw["period"])
        self.time = np.arange(samples) * self.period
        force = raw.get("force")
        self.force: Optional[npt.NDArray[np.floating[Any]]] = None if force is None else force.reshape(shape + (samples,))
        if "overshoot_pct" in raw:
            self.metrics: Optional[Frame] = Frame({m: raw[m].reshape(shape) for m in METRICS})
        else:
            self.metrics = None

    @property
    def runs(self) -> int:
        """Number of runs."""
        return int(np.prod(self.shape))

    @property
    def lazy(self) -> bool:
        """Whether ``force`` or the metrics are ``dask.array`` arrays, not yet computed."""
        arrays = [self.force] + ([] if self.metrics is None else list(self.metrics.values()))
        return any(hasattr(a, "__dask_graph__") for a in arrays)

    def compute(self) -> "SweepResult":
        """The result with every lazy array computed (in one pass over the
        cluster) into a NumPy array; an eager result is returned as it is.
        A ``traces="zarr://PATH"`` sweep's ``force`` is read into memory too."""
        if not self.lazy:
            return self
        import dask

        names = ([] if self.force is None else ["force"]) + ([] if self.metrics is None else list(self.metrics))
        arrays = ([] if self.force is None else [self.force]) + ([] if self.metrics is None else list(self.metrics.values()))
        values = dict(zip(names, dask.compute(*arrays)))
        out = object.__new__(SweepResult)
        out.__dict__.update(self.__dict__)
        out.force = values.get("force")
        out.metrics = None if self.metrics is None else Frame({m: values[m] for m in self.metrics})
        return out

    def to_pandas(self) -> Any:
        """One row per run: the parameters and the metrics (needs pandas;
        the metrics of a lazy result are computed)."""
        import pandas as pd

        cols: Dict[str, Any] = {k: v.ravel() for k, v in self.params.items()}
        if self.metrics is not None:
            cols.update({k: np.asarray(v).ravel() for k, v in self.metrics.items()})
        return pd.DataFrame(cols)

    def to_xarray(self) -> Any:
        """An ``xarray.Dataset`` (needs xarray): one dimension per swept
        parameter (``run`` for paired runs or no sweep) and ``time``, the
        parameter values as coordinates, the metrics and ``force`` as
        variables, units in each one's ``units`` attribute; the fixed
        parameters are attributes of the dataset."""
        import xarray as xr

        dims: Tuple[str, ...] = tuple(self.axes) if self.axes else ("run",)
        coords: Dict[str, Any] = {"time": ("time", self.time, {"units": "s"})}
        attrs: Dict[str, Any] = {"period": self.period}
        if self.axes:
            coords.update({k: (k, v, {"units": UNITS[k]}) for k, v in self.axes.items()})
        else:
            coords["run"] = ("run", np.arange(self.runs))
        for k, v in self.params.items():
            if k in self.axes:
                continue
            if np.all(v == v.flat[0]):
                attrs[k] = float(v.flat[0])
            else:
                coords[k] = (dims, v.reshape(self.shape), {"units": UNITS[k]})
        data: Dict[str, Any] = {}
        if self.metrics is not None:
            data.update({m: (dims, self.metrics[m], {"units": UNITS[m]}) for m in METRICS})
        if self.force is not None:
            data["force"] = (dims + ("time",), self.force, {"units": "N"})
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def plot(self, metric: str = "overshoot_pct", ax: Any = None) -> Any:
        """A metric over the grid: a map for two swept parameters, a curve for one."""
        from .plot import sweep_map

        return sweep_map(self, metric=metric, ax=ax)

    def __repr__(self) -> str:
        axes = " × ".join(f"{k}[{len(v)}]" for k, v in self.axes.items()) or f"{self.runs} runs"
        return f"SweepResult({axes}, samples={len(self.time)})"


def _trace_dtype(out: Any, dtype: npt.DTypeLike) -> np.dtype[Any]:
    """The dtype of a sweep's traces, from ``out`` and ``dtype``."""
    if out is not None and not (isinstance(out, np.ndarray) and out.dtype in (np.float64, np.float32)):
        got = out.dtype if isinstance(out, np.ndarray) else type(out).__name__
        raise TypeError(f"out: expected a float64 or float32 ndarray, got {got}")
    if dtype is None:
        return np.dtype(np.float64) if out is None else out.dtype
    kind = np.dtype(dtype)
    if kind not in (np.float64, np.float32):
        raise ValueError(f"sweep: `dtype` is {kind}, must be float64 or float32")
    if out is not None and out.dtype != kind:
        raise ValueError(f"sweep: `dtype` is {kind} but `out` is {out.dtype}: give one of them, or both alike")
    return kind


def sweep(
    plant: Union[TfPlant, SplitJoint, None] = None,
    *,
    gain: npt.ArrayLike = PARAMETERS["gain"],
    stiffness: npt.ArrayLike = PARAMETERS["stiffness"],
    xi: npt.ArrayLike = PARAMETERS["xi"],
    force_ref: npt.ArrayLike = PARAMETERS["force_ref"],
    max_command: npt.ArrayLike = PARAMETERS["max_command"],
    max_rate: npt.ArrayLike = PARAMETERS["max_rate"],
    duration: float = 3.0,
    samples: Optional[int] = None,
    band: float = 0.02,
    grid: bool = True,
    threads: int = 0,
    traces: Union[bool, str] = True,
    metrics: bool = True,
    progress: Optional[bool] = None,
    callback: Optional[Callable[[int, int], object]] = None,
    interval: float = 0.1,
    out: Optional[npt.NDArray[np.floating[Any]]] = None,
    dtype: npt.DTypeLike = None,
    client: Any = None,
    chunk_runs: Optional[int] = None,
    lazy: bool = False,
) -> SweepResult:
    """Runs the force step of :func:`forcectl.step_response` over many parameter values.

    Parameters
    ----------
    plant : TfPlant or SplitJoint, optional
        The plant of every run (default: Nemec & Zlajpah's printed ``G(z)``). Runs on a
        ``TfPlant`` are batched 16 to an instruction stream; ``SplitJoint``
        runs go one by one (threads only).
    gain, stiffness, xi, force_ref, max_command, max_rate : float or array_like
        The step's parameters (units as in :func:`forcectl.step_response`:
        rad/N, N/rad, 1, N, rad, rad/s). A 1-D array sweeps the parameter.
    duration : float
        Simulated time per run, s.
    samples : int, optional
        Ticks per run instead of ``duration`` (``duration = samples × period``).
    band : float
        Settling band of the metrics, fraction of ``F_d``.
    grid : bool
        ``True``: the outer product of the swept parameters, one grid axis per
        parameter in the order of this signature. ``False``: the arrays are
        broadcast together (paired runs).
    threads : int
        Worker threads (0: one per core).
    traces : bool or str
        Keep every force trace (``runs × samples`` floats). With a
        ``client``, ``"zarr://PATH"`` writes them chunk by chunk into a Zarr
        array at PATH (a directory every worker can reach, replaced) instead
        of sending them back, so a sweep larger than memory works; the
        result's ``force`` is then a lazy ``dask.array`` over that store
        (needs zarr and dask.array).
    metrics : bool
        Compute the step metrics of every run.
    progress : bool, optional
        Show a progress bar on stderr (default: when stderr is a terminal).
    callback : callable, optional
        ``callback(done, total)`` every ``interval`` seconds and at the end,
        with the GIL held; an exception from it cancels the sweep and
        propagates.
    interval : float
        Seconds between progress updates (and checks for Ctrl-C).
    out : ndarray, optional
        Where the traces go instead of a new array: ``float64`` or
        ``float32``, C-contiguous, ``runs × samples`` elements (the ``force``
        of an earlier sweep of the same size will do). Repeated sweeps then
        skip allocating and faulting in fresh memory (80 MB for 10 000 runs
        of 1000 samples, as long as the simulation itself); the result's
        ``force`` is a view of ``out``.
    dtype : {None, numpy.float64, numpy.float32}
        The precision of the stored traces (default: ``out``'s, else
        ``float64``). The runs are simulated, and their metrics computed, in
        ``float64`` either way; ``float32`` rounds the stored forces to a
        relative 6e-8 and halves the memory the sweep writes (40 MB for
        10 000 runs of 1000 samples), which in most runs shortens a sweep
        into a fresh array.
    client : dask.distributed.Client, optional
        Run the sweep on this Dask cluster: the runs are cut into chunks of
        ``chunk_runs``, each chunk runs the Rust sweep in a worker with at
        most the worker's threads (and at most ``threads`` when it is not
        0), and the result is the one the local sweep gives, bit for bit.
        A chunk whose worker dies is run again; Ctrl-C cancels the chunks;
        the dashboard shows the progress (``callback`` is called as chunks
        finish). The plant is pickled to the workers (``TfPlant`` and
        ``SplitJoint`` both pickle). ``out`` cannot be given with it.
    chunk_runs : int, optional
        Runs per chunk on a cluster (default 4096).
    lazy : bool
        With a ``client``: return at once and leave the results on the
        cluster. ``force`` and every metric are then ``dask.array`` arrays
        over the running chunks (one block per chunk), nothing comes back
        until they are computed (``SweepResult.compute()``,
        ``to_xarray().compute()``, or any dask operation on them), and
        ``to_xarray()`` is a lazy Dataset. Follow the progress on the
        dashboard (``progress`` and ``callback`` cannot be given with it).

    Returns
    -------
    SweepResult

    Raises
    ------
    ConfigError
        A run's parameter breaks its rule; the message names it, its value and
        the run (in the flat order of the grid).
    TypeError
        ``out`` is not a ``float64`` or ``float32`` ndarray.
    ValueError
        ``out`` is not C-contiguous or writeable, or has the wrong size;
        ``dtype`` is neither ``float64`` nor ``float32``, or not ``out``'s;
        ``lazy`` without a ``client``, or with ``progress`` or ``callback``.
    KeyboardInterrupt
        Ctrl-C during the sweep: the workers stop after their current batch.
    """
    given = {
        "gain": gain,
        "stiffness": stiffness,
        "xi": xi,
        "force_ref": force_ref,
        "max_command": max_command,
        "max_rate": max_rate,
    }
    values: Dict[str, npt.NDArray[np.float64]] = {}
    for name, v in given.items():
        if isinstance(v, (str, bytes)):
            raise TypeError(f"{name}: expected a number or an array of numbers, got {type(v).__name__}")
        try:
            arr = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise TypeError(f"{name}: expected a number or an array of numbers, got {v!r}") from e
        if arr.ndim > 1:
            raise _forcectl.ConfigError(f"sweep: `{name}` has {arr.ndim} dimensions, must have at most 1")
        values[name] = arr
    swept = {k: v for k, v in values.items() if v.ndim == 1}
    if grid:
        shape: Tuple[int, ...] = tuple(len(v) for v in swept.values())
        mesh = np.meshgrid(*swept.values(), indexing="ij") if swept else []
        full = {k: m for k, m in zip(swept, mesh)}
    else:
        shape = np.broadcast_shapes(*(v.shape for v in swept.values())) if swept else ()
        full = {k: np.broadcast_to(v, shape) for k, v in swept.items()}
    if not shape:
        shape = (1,)
    params = {k: (full[k] if k in full else np.full(shape, v)) for k, v in values.items()}
    flat = {k: np.ascontiguousarray(params[k], dtype=np.float64).ravel() if k in full else v.reshape(1) for k, v in values.items()}
    if samples is not None:
        if isinstance(plant, SplitJoint):
            period = plant.main_period
        else:
            period = (plant if plant is not None else TfPlant.riko106()).period
        duration = samples * period
    show = sys.stderr.isatty() if progress is None else progress
    bar = _Bar(sys.stderr) if show else None

    def report(done: int, total: int) -> None:
        if bar is not None:
            bar(done, total)
        if callback is not None:
            callback(done, total)

    runs = int(np.prod(shape))
    out2 = None
    kind = _trace_dtype(out, dtype)
    if out is not None:
        if not out.flags.c_contiguous:
            raise ValueError("sweep: `out` must be C-contiguous (a reshape would copy and the traces be lost)")
        if out.size % runs != 0 or out.size == 0:
            raise ValueError(f"sweep: `out` has {out.size} elements, must be {runs} runs × samples")
        out2 = out.reshape(runs, out.size // runs)
    if client is not None:
        if out is not None:
            raise ValueError("sweep: `out` cannot be given with `client` (the traces come back from the workers)")
        if lazy and (progress or callback is not None):
            raise ValueError("sweep: `progress` and `callback` cannot be given with `lazy` (it returns at once)")
        from . import _dask

        chunk = _dask.DEFAULT_CHUNK_RUNS if chunk_runs is None else chunk_runs
        zarr_path = None
        if isinstance(traces, str):
            if not traces.startswith("zarr://") or len(traces) == len("zarr://"):
                raise ValueError(f"sweep: `traces` = {traces!r} must be True, False or 'zarr://PATH'")
            zarr_path = traces[len("zarr://") :]
        probe: Dict[str, Any] = {}
        if zarr_path is not None or lazy:
            # The length of a run (and the metrics' dtypes), from one run
            # here: the store is made, and the lazy arrays declared, before
            # the chunks start.
            first = {k: v[:1] for k, v in flat.items()}
            probe = dict(_forcectl.sweep_step(plant, duration=duration, band=band, threads=1, traces=False, metrics=metrics, **first))
        if zarr_path is not None and chunk >= 1:
            _dask.create_zarr(zarr_path, runs, int(probe["samples"]), chunk, kind)
        options = dict(duration=duration, band=band, traces=bool(traces), metrics=metrics, single=kind == np.float32)
        job = _dask.Job(plant, flat, runs, chunk, threads, options, zarr_path)
        if lazy:
            raw = _dask.sweep_lazy(client, job, probe)
        else:
            raw = _dask.sweep_on(client, job, report if (bar is not None or callback is not None) else None)
        if zarr_path is not None:
            import dask.array as da

            raw["force"] = da.from_zarr(zarr_path)
        return SweepResult({k: v for k, v in swept.items()} if grid else {}, shape, params, raw)
    if isinstance(traces, str):
        raise ValueError(f"sweep: `traces` = {traces!r} needs a `client` (a Dask cluster); locally use `out=`")
    if lazy:
        raise ValueError("sweep: `lazy` needs a `client` (a Dask cluster)")
    raw = _forcectl.sweep_step(
        plant,
        duration=duration,
        band=band,
        threads=threads,
        traces=traces,
        metrics=metrics,
        progress=report if (bar is not None or callback is not None) else None,
        interval=interval,
        out=out2,
        single=kind == np.float32,
        **flat,
    )
    return SweepResult({k: v for k, v in swept.items()} if grid else {}, shape, params, raw)
