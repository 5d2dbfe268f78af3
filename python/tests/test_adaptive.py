"""Nemec & Zlajpah 1994 Fig. 5–6 from Python: the fixed and the adaptive gain through a
stiffness change, run by the Rust scenario."""

import numpy as np
import pytest

import forcectl

NOMINAL = 350.0


@pytest.fixture(scope="module")
def rise() -> forcectl.StiffnessChange:
    return forcectl.stiffness_change(4.0)


def test_estimate_converges_to_the_new_stiffness(rise: forcectl.StiffnessChange) -> None:
    a = rise.adaptive
    after = a.time >= rise.protocol["change_at"]
    # The true stiffness is the nominal one, then four times it.
    np.testing.assert_array_equal(a.stiffness[~after], NOMINAL)
    np.testing.assert_array_equal(a.stiffness[after], 4.0 * NOMINAL)
    # Within 2 % of 1400 N/rad over the last second, and within the
    # estimator's bounds [350/20, 350·20] throughout.
    last = a.time >= a.time[-1] - 1.0
    assert np.all(np.abs(a.estimate[last] / (4.0 * NOMINAL) - 1.0) < 0.02)
    assert np.all((a.estimate >= NOMINAL / 20) & (a.estimate <= NOMINAL * 20))
    # Before the change it had learnt the nominal one within 2 %.
    before = (a.time > 1.0) & ~after
    assert np.all(np.abs(a.estimate[before] / NOMINAL - 1.0) < 0.02)


def test_adaptive_gain_is_k0_over_the_estimate(rise: forcectl.StiffnessChange) -> None:
    d = rise.design
    assert d["k0"] == pytest.approx(d["gain"] * NOMINAL, rel=1e-12)
    a = rise.adaptive
    # Nemec & Zlajpah 1994 eq. 17 at every tick: K_f K̂_se = K_0.
    np.testing.assert_allclose(a.gain * a.estimate, d["k0"], rtol=1e-12)
    # The fixed gain stays the design gain; it has no estimate.
    np.testing.assert_array_equal(rise.fixed.gain, d["gain"])
    assert np.all(np.isnan(rise.fixed.estimate))
    assert a.metrics["final_gain"] == a.gain[-1] and a.metrics["final_estimate"] == a.estimate[-1]
    # The design: the critical gain over the design gain is above 2 (root locus).
    assert 2.0 < d["critical_gain"] / d["gain"] < 2.5


def test_fixed_gain_bounces_where_the_adaptive_one_settles(rise: forcectl.StiffnessChange) -> None:
    f, a = rise.fixed, rise.adaptive
    change = rise.protocol["change_at"]
    # At four times the stiffness the fixed loop gain is past critical
    # (4 × design > critical): a limit cycle, contact lost every cycle.
    assert 4.0 * rise.design["gain"] > rise.design["critical_gain"]
    assert f.metrics["losses_after_change"] > 10 and np.isnan(f.metrics["settle_after_change"])
    assert a.metrics["contact_losses"] == 0
    # On the printed G(z) a loss is a tick's in-contact → out-of-contact
    # transition: the Rust count equals the trace's.
    for r in (f, a):
        assert len(r.loss_times) == r.metrics["contact_losses"] == forcectl.contact_losses(r.contact)
    # The Rust settle time is the trace's: from it on |F − F_d| ≤ 5 % F_d.
    band = rise.protocol["band"]
    t_settle = change + a.metrics["settle_after_change"]
    k = np.searchsorted(a.time, t_settle - 1e-9)
    assert np.all(np.abs(a.force[k:] - a.force_ref[k:]) <= band * a.force_ref[k:])
    assert abs(a.force[k - 1] - a.force_ref[k - 1]) > band * a.force_ref[k - 1]
    assert a.metrics["settle_after_change"] < 1.0


def test_fall_with_test_step_and_nominal_run() -> None:
    r = forcectl.stiffness_change(0.25, test_step=True, nominal=True)
    assert r.labels == ("fixed", "adaptive", "nominal") and r.nominal is not None
    np.testing.assert_array_equal(r.nominal.stiffness, NOMINAL)
    assert r.protocol["test_force"] == 80.0
    # The adaptive gain restores the nominal rise time within 20 %; the
    # fixed gain, a quarter of the loop gain, is much slower.
    nominal, fixed, adaptive = (x.metrics["rise_time"] for x in (r.nominal, r.fixed, r.adaptive))
    assert abs(adaptive / nominal - 1.0) < 0.2
    assert fixed > 1.5 * nominal
    df = r.to_pandas()
    assert set(df["run"]) == {"fixed", "adaptive", "nominal"} and len(df) == sum(len(x.time) for x in r)
    assert list(r.summary().index) == ["fixed", "adaptive", "nominal"]


def test_stiffness_change_refuses_bad_arguments() -> None:
    with pytest.raises(forcectl.ConfigError) as e:
        forcectl.stiffness_change(-1.0)
    assert e.value.field == "factor"
    with pytest.raises(ValueError, match="plant"):
        forcectl.stiffness_change(4.0, plant="riko")
    with pytest.raises(TypeError):
        forcectl.stiffness_change("4")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        forcectl.stiffness_change(4.0, gain=0.1)  # type: ignore[call-arg]
