"""Named arrays (the common base of forcectl's result objects) and sequences of runs."""

from __future__ import annotations

from typing import Any, Dict, Iterator, Mapping, Sequence, Tuple, TypeVar, Union, overload

import numpy as np
import numpy.typing as npt


#: Unit suffixes of the Rust trace columns, longest first: a column is
#: ``<field>_<unit>`` (``force_ref_n``, ``kz_n_per_m``) or a bare field.
_UNITS = ("_n_per_rad", "_rad_per_n", "_n_per_m", "_rad", "_n", "_m", "_s")

#: Columns whose field name here is not the column's without its unit.
_RENAMED = {"lambda": "forgetting"}


def field_names(columns: Sequence[str]) -> Dict[str, str]:
    """The field name of each Rust trace column (``_forcectl.TASK_COLUMNS``
    and friends): the column without its unit suffix (``time_s`` → ``time``,
    ``kz_n_per_m`` → ``kz``), ``lambda`` → ``forgetting``."""

    def field(c: str) -> str:
        if c in _RENAMED:
            return _RENAMED[c]
        for unit in _UNITS:
            if c.endswith(unit):
                return c[: -len(unit)]
        return c

    return {c: field(c) for c in columns}


class Frame(Mapping[str, npt.NDArray[Any]]):
    """Arrays of equal length under names, readable as attributes.

    ``frame.force`` and ``frame["force"]`` are the same array. Every array has
    one row per sample along its first axis. ``to_pandas()`` gives a
    :class:`pandas.DataFrame` (multi-axis columns are split into ``name[i]``).
    """

    __slots__ = ("_arrays",)

    def __init__(self, arrays: Mapping[str, Any]) -> None:
        # A dask array (a lazy sweep's metrics) stays lazy.
        object.__setattr__(
            self, "_arrays", {k: v if hasattr(v, "__dask_graph__") else np.asarray(v) for k, v in arrays.items()}
        )

    def __getattr__(self, name: str) -> npt.NDArray[Any]:
        try:
            return self._arrays[name]  # type: ignore[no-any-return]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no field {name!r}; fields: {', '.join(self._arrays)}") from None

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __getitem__(self, name: str) -> npt.NDArray[Any]:
        return self._arrays[name]  # type: ignore[no-any-return]

    def __iter__(self) -> Iterator[str]:
        return iter(self._arrays)

    def __len__(self) -> int:
        return len(self._arrays)

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._arrays))

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}{list(v.shape)}" for k, v in self._arrays.items())
        return f"{type(self).__name__}({fields})"

    @property
    def fields(self) -> Tuple[str, ...]:
        """The names of the arrays, in order."""
        return tuple(self._arrays)

    def to_pandas(self) -> Any:
        """The arrays as a :class:`pandas.DataFrame` (needs pandas).

        One-dimensional arrays become columns of their name; an array of
        shape ``(samples, k)`` becomes the columns ``name[0]`` … ``name[k-1]``.
        Arrays that are not one row per sample (metadata) are left out.
        """
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install 'forcectl[pandas]'") from e
        n = max((v.shape[0] for v in self._arrays.values() if v.ndim >= 1), default=0)
        columns: Dict[str, Any] = {}
        for k, v in self._arrays.items():
            if v.ndim == 0 or v.shape[0] != n:
                continue
            if v.ndim == 1:
                columns[k] = v
            else:
                flat = v.reshape(n, -1)
                for i in range(flat.shape[1]):
                    columns[f"{k}[{i}]"] = flat[:, i]
        return pd.DataFrame(columns)


R = TypeVar("R", bound=Frame)


class Runs(Sequence[R]):
    """Several runs of one experiment (each a :class:`Frame`), in order.

    ``runs[i]`` is the i-th run; ``len(runs)``, iteration and ``labels``
    work as for a list. ``to_pandas()`` stacks the runs' traces in long
    format with a ``run`` column (the run's label); ``summary()`` is one
    row of metrics per run.
    """

    __slots__ = ("_runs",)

    def __init__(self, runs: Sequence[R]) -> None:
        self._runs: Tuple[R, ...] = tuple(runs)

    @overload
    def __getitem__(self, i: int) -> R: ...

    @overload
    def __getitem__(self, i: slice) -> Sequence[R]: ...

    def __getitem__(self, i: Union[int, slice]) -> Union[R, Sequence[R]]:
        return self._runs[i]

    def __len__(self) -> int:
        return len(self._runs)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(self.labels)})"

    @property
    def labels(self) -> Tuple[str, ...]:
        """The runs' labels, in order."""
        return tuple(str(getattr(r, "label", i)) for i, r in enumerate(self._runs))

    def to_pandas(self) -> Any:
        """The runs' traces stacked in one :class:`pandas.DataFrame` with a
        ``run`` column holding each run's label (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install 'forcectl[pandas]'") from e
        frames = []
        for label, r in zip(self.labels, self._runs):
            df = r.to_pandas()
            df.insert(0, "run", label)
            frames.append(df)
        return pd.concat(frames, ignore_index=True)

    def summary(self) -> Any:
        """One row per run (index: its label) with its scalar metrics (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("summary() needs pandas: pip install 'forcectl[pandas]'") from e
        rows = [dict(getattr(r, "metrics", None) or {}) for r in self._runs]
        return pd.DataFrame(rows, index=pd.Index(self.labels, name="run"))
