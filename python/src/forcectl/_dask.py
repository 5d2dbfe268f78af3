"""Sweeps on a Dask cluster: the grid cut into chunks of runs, each chunk run
by the Rust sweep in a worker, the results put back together in run order.

Used by :func:`forcectl.sweep` when it is given a ``dask.distributed.Client``.
Every run is simulated alone and the same way whichever chunk, worker or
thread count it lands on, so the result is bit for bit the local sweep's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

from . import _forcectl

#: Runs per chunk unless ``sweep(chunk_runs=...)`` says otherwise.
DEFAULT_CHUNK_RUNS = 4096


def run_chunk(
    plant: Any,
    flat: Dict[str, npt.NDArray[np.float64]],
    threads: int,
    options: Dict[str, Any],
    zarr_rows: Optional[Tuple[str, int, int]] = None,
) -> Dict[str, Any]:
    """Runs one chunk in a worker with at most the worker's threads (all of
    them for ``threads=0``). With ``zarr_rows = (path, first, end)`` the
    chunk's traces go into rows ``first:end`` of the Zarr array at ``path``
    (one Zarr chunk: no two tasks write the same chunk) and are not returned."""
    from distributed import get_worker

    have = get_worker().state.nthreads
    use = have if threads == 0 else min(threads, have)
    # Dask may hand over arrays as views into its message buffers, unaligned.
    own = {k: np.array(v, dtype=np.float64, order="C", copy=True) for k, v in flat.items()}
    raw = dict(_forcectl.sweep_step(plant, threads=use, progress=None, out=None, **options, **own))
    if zarr_rows is not None:
        import zarr

        path, first, end = zarr_rows
        zarr.open_array(store=path, mode="r+")[first:end] = raw.pop("force")
    return raw


def create_zarr(path: str, runs: int, samples: int, chunk_runs: int, dtype: np.dtype[Any]) -> None:
    """An empty ``runs × samples`` Zarr array at ``path`` (replaced if there
    is one), chunked ``chunk_runs`` runs by all samples."""
    import zarr

    zarr.open_array(store=path, mode="w", shape=(runs, samples), chunks=(chunk_runs, samples), dtype=dtype)


def _chunks(runs: int, chunk_runs: int) -> List[Tuple[int, int]]:
    return [(a, min(a + chunk_runs, runs)) for a in range(0, runs, chunk_runs)]


@dataclass(frozen=True)
class Job:
    """A sweep to cut into chunks: the plant, the flat parameter arrays of
    its ``runs`` (length ``runs``, or 1 for a fixed parameter), the options
    of ``_forcectl.sweep_step``, and where the traces go (``zarr_path``, an
    array made by :func:`create_zarr` with the same ``chunk_runs``, or
    back with the result)."""

    plant: Any
    flat: Dict[str, npt.NDArray[np.float64]]
    runs: int
    chunk_runs: int
    threads: int
    options: Dict[str, Any]
    zarr_path: Optional[str] = None

    def submit(self, client: Any) -> Tuple[List[Tuple[int, int]], List[Any]]:
        """The chunks' spans of runs and their futures on ``client`` (each
        run again elsewhere, up to 3 times, if its worker dies)."""
        if self.chunk_runs < 1:
            raise _forcectl.ConfigError(f"sweep: `chunk_runs` = {self.chunk_runs} must be at least 1")
        spans = _chunks(self.runs, self.chunk_runs)
        futures = []
        for a, b in spans:
            part = {k: (v[a:b] if v.size == self.runs and self.runs > 1 else v) for k, v in self.flat.items()}
            rows = None if self.zarr_path is None else (self.zarr_path, a, b)
            futures.append(
                client.submit(run_chunk, self.plant, part, self.threads, self.options, rows, pure=False, retries=3)
            )
        return spans, futures


def sweep_on(client: Any, job: Job, report: Optional[Callable[[int, int], None]]) -> Dict[str, Any]:
    """The raw result of ``_forcectl.sweep_step`` over all the job's runs,
    computed chunk by chunk on ``client``'s workers, ``report(done, runs)``
    as chunks finish. A chunk whose worker dies is run again elsewhere (up
    to 3 times); Ctrl-C cancels the chunks. With a ``zarr_path`` the traces
    are written there and not returned."""
    from distributed import as_completed

    runs = job.runs
    spans, futures = job.submit(client)
    index = {f.key: i for i, f in enumerate(futures)}
    results: List[Optional[Dict[str, Any]]] = [None] * len(futures)
    done = 0
    try:
        for future in as_completed(futures):
            i = index[future.key]
            results[i] = future.result()
            done += spans[i][1] - spans[i][0]
            if report is not None:
                report(done, runs)
    except BaseException:
        client.cancel(futures)
        raise
    parts = [r for r in results if r is not None]
    raw: Dict[str, Any] = {"runs": runs, "samples": parts[0]["samples"], "period": parts[0]["period"]}
    for key in parts[0]:
        if key in raw:
            continue
        raw[key] = np.concatenate([p[key] for p in parts])
    return raw


def sweep_lazy(client: Any, job: Job, probe: Dict[str, Any]) -> Dict[str, Any]:
    """As :func:`sweep_on`, but returns at once with the chunks running on
    the cluster and their results left there: every array of the raw result
    is a ``dask.array`` over the chunks' futures, one block per chunk,
    gathered only when computed. ``probe`` is the raw result of one run
    (without traces), which gives the length of a run, the period and the
    arrays' dtypes without waiting for the cluster."""
    import operator

    import dask.array as da

    spans, futures = job.submit(client)
    samples = int(probe["samples"])
    raw: Dict[str, Any] = {"runs": job.runs, "samples": samples, "period": probe["period"]}
    arrays: Dict[str, Tuple[Tuple[int, ...], np.dtype[Any]]] = {
        k: ((), np.asarray(v).dtype) for k, v in probe.items() if k not in raw
    }
    if job.options["traces"] and job.zarr_path is None:
        arrays["force"] = ((samples,), np.dtype(np.float32 if job.options["single"] else np.float64))
    for key, (tail, dtype) in arrays.items():
        blocks = [
            da.from_delayed(client.submit(operator.getitem, f, key, retries=3), shape=(b - a,) + tail, dtype=dtype)
            for f, (a, b) in zip(futures, spans)
        ]
        raw[key] = da.concatenate(blocks)
    return raw
