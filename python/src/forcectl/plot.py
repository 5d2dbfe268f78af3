"""The papers' figures, drawn with matplotlib (an optional dependency).

- :func:`root_locus` — seed 1 Fig. 2: the discrete root locus of the force
  loop with the critical gain and the gain for a damping ratio marked.
- :func:`force_traces` — force against time for several runs and their
  reference: the step responses of seed 1 Fig. 5–6 (fixed against adaptive
  gain, with :func:`fixed_vs_adaptive` adding the estimated gain), the
  inner- and outer-loop comparisons of seed 2 Fig. 6–10 and polishing, Fig.
  11–12.
- :func:`sweep_map` — a metric over a sweep's grid.

Every function takes an optional ``ax`` (a matplotlib ``Axes``) and returns
the axes it drew on.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator, Mapping, Optional, Sequence

import numpy as np

from ._forcectl import ForceLoop

__all__ = ["fixed_vs_adaptive", "force_traces", "root_locus", "sweep_map"]


def _pyplot() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("plots need matplotlib: pip install 'forcectl[plot]'") from e
    return plt


@contextmanager
def _figure(ax: Any, *args: Any, **kwargs: Any) -> Iterator[Any]:
    """The caller's axes, or new ones (``plt.subplots(*args, **kwargs)``)
    that are closed again if drawing on them fails: a bad argument leaves no
    half-drawn figure behind."""
    if ax is not None:
        yield ax
        return
    plt = _pyplot()
    fig, new = plt.subplots(*args, **kwargs)
    try:
        yield new
    except BaseException:
        plt.close(fig)
        raise


def root_locus(
    loop: Optional[ForceLoop] = None,
    gains: Any = None,
    *,
    zeta: float = 0.5,
    ax: Any = None,
) -> Any:
    """Seed 1 Fig. 2: the closed-loop poles of ``K_f · PI(z) · G(z) · K_se`` as
    ``K_f`` grows, inside the unit circle, with the critical gain (a pole on
    the circle) and the gain for damping ``zeta`` marked.

    Parameters
    ----------
    loop : ForceLoop, optional
        The loop (default: seed 1's printed ``G(z)``, ``K_se`` = 350 N/rad, ξ = 0.997).
    gains : array_like, optional
        Gains to draw, rad/N (default: 400 gains up to 1.5 × the critical gain).
    zeta : float
        Damping ratio whose gain is marked.
    """
    loop = loop if loop is not None else ForceLoop()
    k_crit = loop.critical_gain()
    k_zeta = loop.gain_for_damping(zeta)
    g = np.asarray(gains, dtype=float) if gains is not None else np.linspace(1e-4, 1.5 * k_crit, 400)
    locus = loop.root_locus(g)
    with _figure(ax) as ax:
        th = np.linspace(0, 2 * np.pi, 400)
        ax.plot(np.cos(th), np.sin(th), color="0.6", lw=0.8)
        for j in range(locus.shape[1]):
            ax.plot(locus[:, j].real, locus[:, j].imag, ".", ms=1.5, color="C0")
        for k, name, c in ((k_crit, f"critical K_f = {k_crit:.4g} rad/N", "C3"), (k_zeta, f"ζ = {zeta}: K_f = {k_zeta:.4g} rad/N", "C2")):
            p = loop.poles(k)
            ax.plot(p.real, p.imag, "x", color=c, label=name)
        z0 = loop.plant.poles()
        ax.plot(z0.real, z0.imag, "k+", label="open-loop poles")
        ax.set_aspect("equal")
        ax.set_xlabel("Re z")
        ax.set_ylabel("Im z")
        ax.set_title("Discrete root locus of the force loop")
        ax.legend(loc="lower left", fontsize="small")
    return ax


def force_traces(
    runs: Sequence[Any],
    labels: Optional[Sequence[str]] = None,
    *,
    ax: Any = None,
    reference: bool = True,
    title: Optional[str] = None,
) -> Any:
    """Force against time for several runs (anything with ``time`` and
    ``force`` arrays, and ``force_ref`` for the reference line): seed 1
    Fig. 5–6, seed 2 Fig. 6, 8–12."""
    with _figure(ax) as ax:
        for i, r in enumerate(runs):
            label = labels[i] if labels is not None and i < len(labels) else None
            ax.plot(r.time, r.force, label=label, lw=1.0)
        if reference and runs and "force_ref" in getattr(runs[0], "fields", ()):
            ax.plot(runs[0].time, runs[0].force_ref, "k--", lw=0.8, label="reference")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("force (N)")
        if title:
            ax.set_title(title)
        if labels or reference:
            ax.legend(fontsize="small")
    return ax


def fixed_vs_adaptive(
    fixed: Any,
    adaptive: Any,
    gain: Optional[Mapping[str, Any]] = None,
    *,
    axes: Any = None,
) -> Any:
    """Seed 1 Fig. 5–6: the step response with the fixed and with the adaptive
    gain, and (if ``gain`` gives ``time`` and ``gain`` arrays) the estimated
    gain ``K_f = K_0 / K̂_se`` below. Returns the axes."""
    n = 2 if gain is not None else 1
    with _figure(axes, n, 1, sharex=True, squeeze=False) as drawn:
        if axes is None:
            drawn = drawn[:, 0]
        force_traces([fixed, adaptive], ["fixed gain", "adaptive gain"], ax=drawn[0])
        if gain is not None:
            drawn[1].plot(gain["time"], gain["gain"], color="C2")
            drawn[1].set_ylabel("K_f (rad/N)")
            drawn[1].set_xlabel("time (s)")
    return drawn


def sweep_map(result: Any, metric: str = "overshoot_pct", *, ax: Any = None) -> Any:
    """A metric over a sweep: a colour map over two swept parameters, a curve
    over one."""
    if result.metrics is None:
        raise ValueError("the sweep ran with metrics=False")
    values = np.asarray(result.metrics[metric])
    names = list(result.axes)
    with _figure(ax) as ax:
        if len(names) == 2:
            x, y = result.axes[names[1]], result.axes[names[0]]
            m = ax.pcolormesh(x, y, values, shading="nearest")
            ax.figure.colorbar(m, ax=ax, label=metric)
            ax.set_xlabel(names[1])
            ax.set_ylabel(names[0])
        elif len(names) == 1:
            ax.plot(result.axes[names[0]], values)
            ax.set_xlabel(names[0])
            ax.set_ylabel(metric)
        else:
            ax.plot(values.ravel(), ".")
            ax.set_xlabel("run")
            ax.set_ylabel(metric)
    return ax
