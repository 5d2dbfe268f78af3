"""The papers' figures, drawn with matplotlib (an optional dependency).

- :func:`root_locus` — Nemec & Zlajpah 1994 Fig. 2: the discrete root locus of the force
  loop with the critical gain and the gain for a damping ratio marked.
- :func:`force_traces` — force against time for several runs and their
  reference: the step responses of Nemec & Zlajpah 1994 Fig. 5–6 (fixed against adaptive
  gain, with :func:`fixed_vs_adaptive` adding the estimated gain), the
  inner- and outer-loop comparisons of Pérez-Ubeda et al. 2020 Fig. 6–10 and polishing, Fig.
  11–12.
- :func:`inner_loops` — Pérez-Ubeda et al. 2020 Fig. 6–8: the force along the stroke under
  each inner loop on both plates, and (Fig. 7) the Cartesian stiffness
  ``K_z`` of eq. 12 under the position loop.
- :func:`outer_laws` — Pérez-Ubeda et al. 2020 Fig. 9–10: PD and PV against P, PI and P+FF
  against P.
- :func:`polishing` — Pérez-Ubeda et al. 2020 Fig. 11–12 and Table 8: polishing at each
  reference with force control and without, and the statistics of each
  stroke.
- :func:`sweep_map` — a metric over a sweep's grid.

Every function takes an optional ``ax`` (a matplotlib ``Axes``) and returns
the axes it drew on.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator, Mapping, Optional, Sequence

import numpy as np

from ._forcectl import ForceLoop

__all__ = ["fixed_vs_adaptive", "force_traces", "inner_loops", "outer_laws", "polishing", "root_locus", "sweep_map"]

#: The paper's colours: polymer orange, aluminium blue (Pérez-Ubeda et al. 2020 Fig. 6, 8).
PLATE_COLOURS = {"polymer": "tab:orange", "aluminium": "tab:blue"}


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
    """Nemec & Zlajpah 1994 Fig. 2: the closed-loop poles of ``K_f · PI(z) · G(z) · K_se`` as
    ``K_f`` grows, inside the unit circle, with the critical gain (a pole on
    the circle) and the gain for damping ``zeta`` marked.

    Parameters
    ----------
    loop : ForceLoop, optional
        The loop (default: Nemec & Zlajpah's printed ``G(z)``, ``K_se`` = 350 N/rad, ξ = 0.997).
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
    runs: Any,
    labels: Optional[Sequence[str]] = None,
    *,
    ax: Any = None,
    reference: bool = True,
    title: Optional[str] = None,
    colours: Optional[Sequence[Any]] = None,
) -> Any:
    """Force against time for several runs: Nemec & Zlajpah 1994 Fig. 5–6, Pérez-Ubeda et al. 2020
    Fig. 6, 8–12.

    Parameters
    ----------
    runs : sequence or result
        Anything with ``time`` (s) and ``force`` (N) arrays, and ``force_ref``
        for the reference line: a list of runs, or a result holding runs
        (:class:`forcectl.sim.StiffnessChange`, :class:`forcectl.ur3.InnerLoops`,
        :class:`~forcectl.ur3.OuterLaws`, :class:`~forcectl.ur3.Polishing`).
    labels : sequence of str, optional
        One per run (default: each run's ``label``, if it has one).
    ax : matplotlib Axes, optional
    reference : bool
        Draw the first run's reference as a dashed line.
    title : str, optional
    colours : sequence, optional
        One matplotlib colour per run.
    """
    runs = list(runs)
    if labels is None and runs and all(hasattr(r, "label") for r in runs):
        labels = [str(r.label) for r in runs]
    with _figure(ax) as ax:
        for i, r in enumerate(runs):
            label = labels[i] if labels is not None and i < len(labels) else None
            colour = colours[i] if colours is not None and i < len(colours) else None
            ax.plot(r.time, r.force, label=label, lw=1.0, color=colour)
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
    """Nemec & Zlajpah 1994 Fig. 5–6: the step response with the fixed and with the adaptive
    gain; if ``gain`` gives ``time`` and ``gain`` arrays, the gain ``K_f =
    K_0 / K̂_se`` below (rad/N), and if it also gives ``estimate`` and
    ``stiffness`` (N/rad, e.g. an :class:`forcectl.sim.AdaptiveRun`), the
    estimated against the true stiffness below that. Returns the axes.

    ``forcectl.stiffness_change(4.0).plot()`` draws it from the Rust runs.
    """
    panels = 1
    if gain is not None:
        panels = 3 if "estimate" in gain and "stiffness" in gain else 2
    with _figure(axes, panels, 1, sharex=True, squeeze=False) as drawn:
        if axes is None:
            drawn = drawn[:, 0]
        force_traces([fixed, adaptive], ["fixed gain", "adaptive gain"], ax=drawn[0])
        if gain is not None:
            drawn[1].plot(gain["time"], gain["gain"], color="C2")
            drawn[1].set_ylabel("K_f (rad/N)")
            drawn[-1].set_xlabel("time (s)")
        if panels == 3 and gain is not None:
            drawn[2].plot(gain["time"], gain["stiffness"], "k--", lw=0.8, label="true K_se")
            drawn[2].plot(gain["time"], gain["estimate"], color="C1", label="estimate")
            drawn[2].set_ylabel("K_se (N/rad)")
            drawn[2].legend(fontsize="small")
    return drawn


def inner_loops(result: Any, *, axes: Any = None) -> Any:
    """Pérez-Ubeda et al. 2020 Fig. 6–8: for each inner loop of ``result`` (a
    :class:`forcectl.ur3.InnerLoops`) the force against time on the polymer
    (orange) and the aluminium plate (blue), and, last, Fig. 7: the force
    under the incremental position loop on polymer with eq. 12's ``K_z``
    (kN/m) on a second axis. Returns the axes (one per loop, then Fig. 7's)."""
    loops: list[str] = []
    for r in result:
        if r.loop not in loops:
            loops.append(r.loop)
    with _figure(axes, len(loops) + 1, 1, figsize=(7, 2.4 * (len(loops) + 1)), squeeze=False) as drawn:
        if axes is None:
            drawn = drawn[:, 0]
        for ax, loop in zip(drawn, loops):
            runs = [r for r in result if r.loop == loop]
            force_traces(
                runs,
                [r.plate for r in runs],
                ax=ax,
                colours=[PLATE_COLOURS.get(r.plate) for r in runs],
                title=runs[0].loop_name,
            )
        fig7 = next((r for r in result if r.loop == "incremental" and r.plate == "polymer"), None)
        ax = drawn[len(loops)]
        if fig7 is not None:
            ax.plot(fig7.time, fig7.force, color=PLATE_COLOURS["polymer"], lw=1.0, label="force")
            ax.set_ylabel("force (N)")
            ax.set_xlabel("time (s)")
            twin = ax.twinx()
            twin.plot(fig7.time, fig7.kz * 1e-3, color="C2", lw=1.0, label="K_z")
            twin.set_ylabel("K_z (kN/m)")
            ax.set_title("stiffness along the stroke, incremental position loop (Fig. 7)")
    return drawn


def outer_laws(result: Any, *, axes: Any = None) -> Any:
    """Pérez-Ubeda et al. 2020 Fig. 9–10 from a :class:`forcectl.ur3.OuterLaws`: PD (blue)
    and PV (yellow) against P (orange), then PI and P+FF against P. Returns
    the two axes."""
    colours = {"p": "tab:orange", "pd": "tab:blue", "pv": "gold", "pi": "tab:blue", "p_ff": "tab:green", "piv": "tab:purple"}
    with _figure(axes, 2, 1, figsize=(7, 5), sharex=True, squeeze=False) as drawn:
        if axes is None:
            drawn = drawn[:, 0]
        for ax, laws, title in (
            (drawn[0], ("p", "pd", "pv"), "PD vs PV (Fig. 9)"),
            (drawn[1], ("p", "pi", "p_ff"), "PI vs P + FF (Fig. 10)"),
        ):
            runs = [r for law in laws for r in result if r.law == law and r.derivative == "per_sample"]
            force_traces(runs, [r.law_name for r in runs], ax=ax, colours=[colours[r.law] for r in runs], title=title)
    return drawn


def polishing(result: Any, *, axes: Any = None) -> Any:
    """Pérez-Ubeda et al. 2020 Fig. 11–12 and Table 8 from a :class:`forcectl.ur3.Polishing`:
    one panel per reference with force control (the first also showing the
    run without force control, green, as Fig. 11), then the statistics of
    each stroke (mean ± std, min and max, N, against each run's reference).
    Returns the axes."""
    controlled = [r for r in result if r.kind == "controlled"]
    uncontrolled = [r for r in result if r.kind == "uncontrolled"]
    n = len(controlled) + 1
    with _figure(axes, n, 1, figsize=(7, 2.6 * n), squeeze=False) as drawn:
        if axes is None:
            drawn = drawn[:, 0]
        for i, r in enumerate(controlled):
            runs = [r] + (uncontrolled if i == 0 else [])
            force_traces(
                runs,
                [x.label for x in runs],
                ax=drawn[i],
                colours=["tab:blue", "tab:green"][: len(runs)],
                title=f"polishing, reference {r.reference:g} N (Fig. {11 + i})",
            )
        ax = drawn[n - 1]
        stats = [r for r in result if r.metrics is not None]
        x = np.arange(len(stats))
        mean = np.array([r.metrics["mean"] for r in stats])
        std = np.array([r.metrics["std"] for r in stats])
        lo = np.array([r.metrics["min"] for r in stats])
        hi = np.array([r.metrics["max"] for r in stats])
        ax.bar(x, mean, yerr=std, color=["tab:blue" if r.kind == "controlled" else "tab:green" for r in stats], capsize=4)
        ax.vlines(x, lo, hi, colors="k", lw=1.0, label="min to max")
        ax.scatter(x, [r.reference for r in stats], marker="_", s=400, color="k", label="reference")
        ax.set_xticks(x)
        ax.set_xticklabels([r.label for r in stats], fontsize="small")
        ax.set_ylabel("force over the stroke (N)")
        ax.set_title("per-stroke statistics (Table 8)")
        ax.legend(fontsize="small")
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
