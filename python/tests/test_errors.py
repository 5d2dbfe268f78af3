"""Every Rust error kind reaches Python as its documented exception, with
the field and the value in the message."""

import pathlib

import numpy as np
import pytest

import forcectl


def test_config_error_of_a_core_block() -> None:
    with pytest.raises(forcectl.ConfigError) as e:
        forcectl.IncrementalPi([0.06, -0.5])
    err = e.value
    assert isinstance(err, ValueError) and isinstance(err, forcectl.ForcectlError)
    assert (err.block, err.field, err.axis, err.value, err.rule) == ("IncrementalPi", "gain", 1, -0.5, "must be > 0")
    assert str(err) == "IncrementalPi: `gain[1]` = -0.5 must be > 0"


def test_config_error_of_the_simulator() -> None:
    with pytest.raises(forcectl.ConfigError, match=r"TfPlant: `den` = .* must describe a stable system"):
        forcectl.TfPlant([0.0, 1.0], [1.0, -2.0])
    with pytest.raises(forcectl.ConfigError, match=r"StepScenario: `stiffness` = -1 must be > 0"):
        forcectl.step_response(stiffness=-1.0)


def test_config_error_of_a_sweep_names_the_run() -> None:
    gains = np.linspace(0.01, 0.2, 20)
    gains[13] = np.nan
    with pytest.raises(forcectl.ConfigError) as e:
        forcectl.sweep(gain=gains, samples=10, progress=False)
    assert (e.value.field, e.value.axis, e.value.rule) == ("gain", 13, "must be finite")
    assert "run 13" in str(e.value) and "NaN" in str(e.value)


def test_argument_shape_is_a_config_error_naming_the_argument() -> None:
    with pytest.raises(forcectl.ConfigError, match=r"`xi` = 3 must have 1 or 2 entries"):
        forcectl.IncrementalPi([0.1, 0.2], [0.9, 0.9, 0.9])
    pi = forcectl.IncrementalPi([0.1, 0.2])
    with pytest.raises(forcectl.ConfigError, match=r"`error` = 3"):
        pi.step([1.0, 2.0, 3.0])


def test_design_error() -> None:
    lp = forcectl.ForceLoop()
    with pytest.raises(forcectl.DesignError) as e:
        lp.critical_gain(lo=1e-6, hi=1e-3, points=10)
    assert isinstance(e.value, ArithmeticError)
    assert (e.value.kind, e.value.what, e.value.lo, e.value.hi) == ("not_in_range", "instability", 1e-6, 1e-3)
    assert "instability not reached for gains in [0.000001, 0.001]" in str(e.value)
    # A bad search range is a configuration error, not a design error.
    with pytest.raises(forcectl.ConfigError, match=r"GainSearch: `points` = 1 must be >= 2"):
        lp.critical_gain(points=1)


def test_log_error(tmp_path: pathlib.Path) -> None:
    missing = tmp_path / "nowhere.mcap"
    with pytest.raises(forcectl.LogError) as e:
        forcectl.read_log(missing)
    assert isinstance(e.value, OSError)
    assert e.value.kind == "open" and e.value.path == str(missing)
    assert str(missing) in str(e.value)
    not_mcap = tmp_path / "text.mcap"
    not_mcap.write_text("not an MCAP file")
    with pytest.raises(forcectl.LogError) as e:
        forcectl.read_log(not_mcap)
    assert e.value.kind == "read"
    with pytest.raises(forcectl.LogError) as e:
        forcectl.LogWriter(tmp_path / "no" / "such" / "dir.mcap")
    assert e.value.kind == "create"


def test_wrong_types_raise_type_error() -> None:
    with pytest.raises(TypeError, match="expected a number or a sequence of numbers, got str 'fast'") as e:
        forcectl.IncrementalPi("fast")
    assert any("gain" in n for n in getattr(e.value, "__notes__", []))
    with pytest.raises(TypeError):
        forcectl.LowPass("50")
    with pytest.raises(TypeError, match="plant: expected a TfPlant, a SplitJoint or None"):
        forcectl.step_response(plant=42)
    with pytest.raises(TypeError, match="gain"):
        forcectl.sweep(gain="abc", progress=False)
    with pytest.raises(TypeError, match="unknown joint parameter"):
        forcectl.JointPlant(params={"k_q": 1.0})


def test_unknown_keyword_arguments_are_refused() -> None:
    with pytest.raises(TypeError, match="unexpected keyword argument 'gian'"):
        forcectl.IncrementalPi(gian=0.06)
    with pytest.raises(TypeError, match="unexpected keyword argument 'stifness'"):
        forcectl.step_response(stifness=350.0)
    with pytest.raises(TypeError, match="unexpected keyword argument"):
        forcectl.sweep(stifness=[1.0], progress=False)  # type: ignore[call-arg]


def test_model_error(tmp_path: pathlib.Path) -> None:
    root = pathlib.Path(__file__).resolve().parents[2]
    good = forcectl.load_joint_params(root / "models" / "riko106_joint.toml")
    assert good["position_gain"] == 1400.0 and good["params"]["n"] == pytest.approx(1 / 70)
    forcectl.JointPlant(params=good["params"])
    bad = tmp_path / "joint.toml"
    bad.write_text((root / "models" / "riko106_joint.toml").read_text().replace("resistance = 0.91", "resistance = -0.91"))
    with pytest.raises(forcectl.ModelError) as e:
        forcectl.load_joint_params(bad)
    assert isinstance(e.value, ValueError)
    assert e.value.kind == "param" and e.value.file == str(bad)
    assert "resistance" in str(e.value) and "-0.91" in str(e.value)


def test_identify_error_names_what_to_record() -> None:
    # 100 samples: below the default search's minimum of 148 (13 lags and
    # 10 rows per parameter of the largest candidate, over the 70 % that estimate).
    rng = np.random.default_rng(1)
    u = np.sign(rng.standard_normal(100))
    with pytest.raises(forcectl.IdentifyError) as e:
        forcectl.identify((u, 30.0 + u), period=0.01)
    err = e.value
    assert isinstance(err, ValueError) and isinstance(err, forcectl.ForcectlError)
    assert err.kind == "too_short"
    assert "100 usable samples" in str(err) and "record at least" in str(err)
    # A constant command explains nothing.
    with pytest.raises(forcectl.IdentifyError) as e:
        forcectl.identify((np.ones(1000), 30.0 + rng.standard_normal(1000)), period=0.01)
    assert e.value.kind == "no_excitation" and "PRBS" in str(e.value)
    with pytest.raises(forcectl.IdentifyError) as e:
        forcectl.identify((np.sign(rng.standard_normal(1000)), np.zeros(1000)), period=0.01)
    assert e.value.kind == "no_contact"


def test_series_error_names_the_missing_channel(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "force_only.mcap"
    with forcectl.LogWriter(path) as log:
        for k in range(50):
            log.write_force(k * 10_000_000, [30.0 + 0.1 * k])
    with pytest.raises(forcectl.SeriesError) as e:
        forcectl.identify(path)
    err = e.value
    assert isinstance(err, ValueError) and isinstance(err, forcectl.ForcectlError)
    assert (err.kind, err.topic) == ("missing_channel", "/controller")
    assert "record the force loop's law output u (/controller)" in str(err)
