"""forcectl.identify on a simulated run of the printed G(z) of Nemec & Zlajpah
1994 at 350 N/rad (``forcectl identify --simulate printed`` writes the MCAP
log), checked against identification software written elsewhere: the same
ARX fit as sysidentpy on the same data, and the poles against nfoursid's
N4SID."""

from __future__ import annotations

import pathlib
import subprocess
from typing import Tuple

import numpy as np
import pytest

import forcectl
from test_run_cli import _binary

#: The true loop's critical gain, closed form −2 D(−1) / (K_se (1 + ξ) N(−1)).
CRITICAL = 0.22442


@pytest.fixture(scope="module")
def run_log(tmp_path_factory: pytest.TempPathFactory) -> Tuple[pathlib.Path, pathlib.Path]:
    exe = _binary()
    assert exe is not None, "build the forcectl binary first (cargo build -p forcectl-cli)"
    d = tmp_path_factory.mktemp("identify")
    log, model = d / "run.mcap", d / "m.toml"
    subprocess.run([str(exe), "identify", str(log), "--simulate", "printed", "--model", str(model)],
                   check=True, capture_output=True)
    return log, model


def test_identify_a_log_and_read_its_model_file(run_log: Tuple[pathlib.Path, pathlib.Path]) -> None:
    log, model_file = run_log
    m = forcectl.identify(log)
    assert m.delay == 1
    k = m.force_loop(0.997).critical_gain()
    assert abs(k / CRITICAL - 1) < 0.05
    assert m.k_se is not None and abs(m.k_se / 350 - 1) < 0.01
    lo, hi = np.array(m.ci95).T
    assert np.all(lo < np.array(m.theta)) and np.all(np.array(m.theta) < hi)
    assert m.covariance.shape == (len(m.theta), len(m.theta))
    # The file the CLI wrote holds the same model.
    f = forcectl.read_model(model_file)
    assert f.delay == m.delay and np.allclose(f.a, m.a, rtol=0, atol=0) and np.allclose(f.b, m.b, rtol=0, atol=0)
    # python-control: the same poles and DC gain.
    import control

    tf = m.to_transfer_function()
    assert tf.dt == pytest.approx(0.01)
    assert np.allclose(np.sort_complex(control.poles(tf)), np.sort_complex(m.poles()), atol=1e-9)
    assert control.dcgain(tf) == pytest.approx(sum(m.b) / (1 + sum(m.a)), rel=1e-9)


def _series(log: pathlib.Path) -> Tuple[np.ndarray, np.ndarray]:
    d = forcectl.identify(log).extra
    lo, hi = d["range"]
    return np.asarray(d["command"][lo:hi]), np.asarray(d["force"][lo:hi])


def test_same_arx_fit_as_sysidentpy(run_log: Tuple[pathlib.Path, pathlib.Path]) -> None:
    from sysidentpy.basis_function import Polynomial
    from sysidentpy.model_structure_selection import FROLS
    from sysidentpy.parameter_estimation import LeastSquares

    u, y = _series(run_log[0])
    na, nb = 2, 2
    ours = forcectl.identify((u, y), period=0.01, orders=(1, na, nb), method="arx")
    split = ours.extra["validation_start"]
    model = FROLS(
        order_selection=False,
        n_terms=na + nb + 1,
        ylag=na,
        xlag=nb,
        estimator=LeastSquares(),
        basis_function=Polynomial(degree=1),
        model_type="NARMAX",
    )
    model.fit(X=u[:split].reshape(-1, 1), y=y[:split].reshape(-1, 1))
    theirs = {int(code[0]): float(t) for code, t in zip(model.final_model, model.theta.ravel())}
    # sysidentpy's codes: 0 the constant, 1001 y(k-1), 2001 x(k-1), ...;
    # its y terms are +coefficients of y(k-i), ours the a_i of A = 1 + a1 z^-1 + ...
    expected = {1000 + i + 1: -ours.a[i] for i in range(na)}
    expected.update({2000 + j + 1: ours.b[j] for j in range(nb)})
    expected[0] = ours.offset
    assert set(theirs) == set(expected)
    for code, value in expected.items():
        assert theirs[code] == pytest.approx(value, rel=1e-6), code


def test_poles_agree_with_nfoursid(run_log: Tuple[pathlib.Path, pathlib.Path]) -> None:
    import pandas as pd
    from nfoursid.nfoursid import NFourSID

    u, y = _series(run_log[0])
    ours = forcectl.identify((u, y), period=0.01)
    df = pd.DataFrame({"u": u - u.mean(), "y": y - y.mean()})
    n4 = NFourSID(df, output_columns=["y"], input_columns=["u"], num_block_rows=20)
    n4.subspace_identification()
    # N4SID at the order the search chose (4 here).
    ss, _ = n4.system_identification(rank=len(ours.a))
    theirs = np.linalg.eigvals(ss.a)
    mine = ours.poles()
    # The poles of the printed G(z) that 10 s resolve, 0.951 and 0.496: both
    # programs within 0.02 of the truth and within 0.01 of each other. The
    # rest (a pole cancelled by a zero, near -0.75 in both) within 0.1.
    for true in (0.95139, 0.49609):
        a, b = mine[np.argmin(np.abs(mine - true))], theirs[np.argmin(np.abs(theirs - true))]
        assert abs(a - true) < 0.02 and abs(b - true) < 0.02 and abs(a - b) < 0.01, (mine, theirs)
    for z in mine[np.abs(mine) > 0.1]:
        assert np.min(np.abs(theirs - z)) < 0.1, (mine, theirs)


def test_gain_margin_of_the_1994_loop_against_python_control() -> None:
    """The loop of Nemec & Zlajpah 1994 (printed G(z), 350 N/rad, ξ = 0.997) at
    0.06 rad/N: its root locus leaves the unit circle through z = −1, so the
    gain margin is K_crit/K_f = 1/|L(−1)|, with L(−1) evaluated by
    python-control itself. python-control's own ``stability_margins`` does
    not find it (0.10.2 reports 2.7e-7 at ω = 0, the PI's integrator)."""
    loop = forcectl.ForceLoop(forcectl.TfPlant.riko106(), stiffness=350.0, xi=0.997)
    ours = loop.critical_gain() / 0.06
    L = forcectl.open_loop(loop, 0.06)
    at_minus_1 = complex(L(-1.0))
    assert at_minus_1.real < 0 and abs(at_minus_1.imag) < 1e-12
    assert ours == pytest.approx(1 / abs(at_minus_1), rel=1e-8)
    assert ours == pytest.approx(3.74, abs=0.01)
