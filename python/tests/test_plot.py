"""The figures draw (off-screen) with the data they are given."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import forcectl  # noqa: E402
from forcectl import plot  # noqa: E402


def test_root_locus_of_nemec1994_fig2_marks_the_design_gains() -> None:
    ax = plot.root_locus()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("critical K_f = 0.2244" in s for s in labels)
    assert any("ζ = 0.5: K_f = 0.09968" in s for s in labels)
    plt.close("all")


def test_force_traces_and_result_plot() -> None:
    a = forcectl.step_response(gain=0.06, duration=1.0)
    b = forcectl.step_response(gain=0.15, duration=1.0)
    ax = plot.force_traces([a, b], ["K_f = 0.06", "K_f = 0.15"])
    assert len(ax.lines) == 3
    np.testing.assert_array_equal(ax.lines[1].get_ydata(), b.force)
    a.plot()
    axes = plot.fixed_vs_adaptive(a, b, {"time": a.time, "gain": np.full(len(a.time), 0.06)})
    assert len(axes) == 2
    plt.close("all")


def test_sweep_map_and_frames_to_pandas() -> None:
    r = forcectl.sweep(gain=np.linspace(0.02, 0.1, 4), stiffness=[200.0, 350.0, 500.0], duration=0.5, progress=False)
    ax = r.plot("overshoot_pct")
    assert ax.get_xlabel() == "stiffness" and ax.get_ylabel() == "gain"
    df = forcectl.step_response(duration=0.2).to_pandas()
    assert list(df.columns) == ["time", "force_ref", "force", "command", "position", "contact"]
    plt.close("all")


def test_seed_figures_draw_and_close() -> None:
    r = forcectl.stiffness_change(4.0)
    axes = r.plot()
    assert len(axes) == 3
    np.testing.assert_array_equal(axes[2].lines[1].get_ydata(), r.adaptive.estimate)
    inner = forcectl.ur3.inner_loops(stroke=(0.16, 0.165, 0.001))
    axes = inner.plot()
    assert len(axes) == 4 and [len(ax.lines) for ax in axes[:3]] == [3, 3, 3]
    outer = forcectl.ur3.outer_laws(stroke=(0.0, 0.004, 0.002))
    axes = outer.plot()
    assert [t.get_text() for t in axes[1].get_legend().get_texts()][:3] == ["P", "PI", "P+FF"]
    polish = forcectl.ur3.polishing(stroke=(0.0, 0.004, 0.002))
    axes = polish.plot()
    assert len(axes) == 3
    ax = plot.force_traces(polish)
    assert len(ax.lines) == 4
    assert plt.get_fignums()
    plt.close("all")
    assert not plt.get_fignums()
