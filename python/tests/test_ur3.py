"""Pérez-Ubeda et al.'s experiments from Python (the quick protocols of the Rust
experiments): the inner-loop ranking of §6.1, the outer laws of §6.2 and
polishing of §6.3."""

import numpy as np
import pytest

import forcectl
from forcectl import ur3


@pytest.fixture(scope="module")
def inner() -> ur3.InnerLoops:
    return ur3.inner_loops()


@pytest.fixture(scope="module")
def polish() -> ur3.Polishing:
    return ur3.polishing()


def test_inner_loop_ranking(inner: ur3.InnerLoops) -> None:
    assert len(inner) == 6
    fd = 5.0
    for plate in ("polymer", "aluminium"):
        v = inner.get("velocity", plate)
        # Fig. 8: the velocity loop holds 5 N along the whole stroke on both
        # plates: every quarter within 1 %, the mean within 1 %.
        assert v.completed and len(v.segments.mean) == 4
        assert v.worst_segment_error < 0.01
        assert v.metrics is not None and v.metrics["error_pct"] < 1.0
        # The most uniform force: a smaller spread and segment error than
        # any position loop that covered the stroke.
        for loop in ("absolute", "incremental"):
            p = inner.get(loop, plate)
            if p.metrics is not None:
                assert v.metrics["std"] < p.metrics["std"], (loop, plate)
                assert v.worst_segment_error < p.worst_segment_error
    # The absolute loop: on aluminium it bounces (contact lost more than
    # twice, or the emergency stop); where it covers the stroke its force
    # drifts by more than 8 % with the falling stiffness (Fig. 6–7).
    al = inner.get("absolute", "aluminium")
    assert al.contact_losses > 2 or al.emergency_stop is not None
    poly = inner.get("absolute", "polymer")
    assert poly.completed and poly.contact_losses == 0 and poly.drift < -0.08
    assert poly.segments.active_k[-1] < 0.9 * poly.segments.active_k[0]
    # The metrics are those of the trace over the stroke.
    t, f = poly.window("force")
    assert poly.metrics is not None
    assert poly.metrics["mean"] == pytest.approx(np.mean(f), rel=1e-12)
    assert poly.metrics["std"] == pytest.approx(np.std(f, ddof=1), rel=1e-9)
    assert poly.metrics["max"] == np.max(f) and poly.metrics["min"] == np.min(f)
    assert poly.metrics["above"] == np.sum(f > fd + 1.0) and poly.metrics["below"] == np.sum(f < fd - 1.0)
    df = inner.to_pandas()
    assert set(df["run"]) == set(inner.labels) and "force" in df.columns


def test_polishing_with_and_without_force_control(polish: ur3.Polishing) -> None:
    assert [r.kind for r in polish] == ["controlled", "controlled", "uncontrolled"]
    paper_sigma = {5.0: 0.2591, 10.0: 0.2975}  # Table 8, N
    for r in polish.controlled:
        # Table 8: with PIV the mean within 2 % of 5 N and 10 N, no contact
        # lost, and the spread of the friction vibration within a factor of
        # 1.5 of the paper's. (On this short stroke the plate's tilt barely
        # shows, so the position-only run spreads about as much; over the
        # full stroke it spreads more: tests/perez_ubeda2020_polishing.rs.)
        assert r.metrics is not None
        assert abs(r.metrics["mean"] - r.reference) < 0.02 * r.reference
        assert r.contact_losses == 0
        sigma = paper_sigma[r.reference]
        assert sigma / 1.5 < r.metrics["std"] < sigma * 1.5, (r.reference, r.metrics["std"])
    m = polish.uncontrolled.metrics
    # Without force control the tilted plate leaves the force > 20 % low.
    assert m is not None and m["error_pct"] > 20.0 and m["mean"] < 5.0
    assert m["error_pct"] == pytest.approx(100 * abs(m["mean"] - 5.0) / 5.0, rel=1e-12)


def test_outer_laws_short_stroke() -> None:
    runs = ur3.outer_laws(stroke=(0.0, 0.01, 0.002))
    assert [r.law for r in runs] == ["p", "pv", "pd", "pi", "piv", "p_ff", "pd"]
    assert runs.get("pd", "as_printed").derivative == "as_printed"
    for law in ("p", "pv", "pi", "piv", "p_ff"):
        r = runs.get(law)
        # Table 6: every law but PD within 2 % of 5 N on the velocity loop.
        assert r.completed and r.metrics is not None and r.metrics["error_pct"] < 2.0, law
        assert r.points is not None and len(r.points) == 7 and r.total is not None
        assert r.impact is not None and r.impact["peak"] >= 5.0
    # PD with K_df as printed bounces: its spread is the largest.
    spread = {r.label: r.metrics["std"] for r in runs if r.metrics is not None}
    assert max(spread, key=spread.__getitem__) == runs.get("pd", "as_printed").label


def test_ur3_arguments_are_checked() -> None:
    with pytest.raises(forcectl.ConfigError) as e:
        ur3.inner_loops(stroke=(0.16, 0.17, 0.0))
    assert (e.value.block, e.value.field) == ("Stroke", "speed")
    with pytest.raises(forcectl.ConfigError) as e:
        ur3.outer_laws(stroke=(0.1, 0.10005, 0.002))
    assert (e.value.block, e.value.field, e.value.value) == ("Stroke", "length", pytest.approx(5e-5))
    with pytest.raises(forcectl.ConfigError) as e:
        ur3.polishing(stroke=(5.0, 5.01, 0.002))
    assert e.value.field == "y"
    with pytest.raises(ValueError, match="protocol"):
        ur3.outer_laws(protocol="long")
    with pytest.raises(ValueError, match="material"):
        ur3.outer_laws(material="wood")
    with pytest.raises(TypeError):
        ur3.outer_laws(force_ref="5")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        ur3.polishing(gain=1.0)  # type: ignore[call-arg]
