//! The stiffness experiments of Nemec & Zlajpah 1994 §2.3 (Fig. 5–6): fixed against
//! adaptive gain when the contact stiffness rises, falls, or is anything
//! from 0.1 to 10 times the nominal one.
//!
//! # Protocol
//!
//! Every experiment runs the same time line on [`run_adaptive`]:
//!
//! | time | event |
//! |---|---|
//! | 0 | `F_d`: 0 → [`INITIAL_FORCE`] (60 N) at the nominal 350 N/rad; the estimator learns from this transient |
//! | [`CHANGE_AT_NS`] (2 s) | the stiffness changes by the factor, force continuous ([`ChangeMode::ForceContinuous`]), and `F_d` → [`HELD_FORCE`] (70 N, the deburring force of §4) |
//! | [`TEST_AT_NS`] (3 s, fall and sweep) | `F_d` → [`TEST_FORCE`] (80 N): the step whose rise time, overshoot and settling are compared |
//!
//! At a force-continuous change nothing moves, so nothing shows the new
//! stiffness — neither to the estimator nor to the force — until the loop
//! is disturbed: the step to 70 N at the change is that disturbance (the
//! estimator's excitation), and it meets the new stiffness with the old gain,
//! the adaptive law's worst case.
//!
//! # Design
//!
//! [`Experiment::new`]: `ξ` = [`XI`] (0.8) and `K_f` for ζ = [`ZETA`] (0.5) on the
//! nominal loop of each plant, from the root-locus tools; `K_0 = K_f · 350`.
//! Nemec & Zlajpah's ξ = 0.997 leaves a slow integral mode (τ ≈ 6.8 s on the printed
//! `G(z)`) that makes "within 5 % in 1 s" impossible for any gain; 0.8 puts
//! it at τ ≈ 60 ms (printed) and 90 ms (joint) and keeps the ratio of
//! critical to design gain near the paper's 2.2 (2.18 on the printed `G(z)`;
//! REPRODUCTION.md, Nemec & Zlajpah 1994 §2.3, says why not 0.9).
//!
//! The estimator ([`estimator_config`]): the state-variable filter of eq. 16
//! with `b` = 50 ms, RLS with the variable forgetting factor of Fortescue et
//! al. (`Σ0` = [`SIGMA0`], `λ_min` = [`LAMBDA_MIN`]), updates only in
//! contact and above a filtered velocity of [`EXCITATION`] rad/s, the
//! estimate bounded to `[350/20, 350·20]` N/rad (hence `K_f` to
//! `[K_0/7000, K_0/17.5]`), 10 updates before the gain follows.

use forcectl::adapt::{Forgetting, StiffnessEstimatorConfig};
use nalgebra::Vector1;

use super::adaptive::{
    AdaptiveResult, AdaptiveScenario, ChangeMode, GainMode, LoopDesign, NOMINAL_STIFFNESS, ReferenceStep, Riko106Plant,
    StiffnessChange, design_tf, run_adaptive,
};
use crate::design::{C64, DesignError, ForceLoop, spectral_radius};
use crate::metrics::StepMetrics;

/// PI zero `ξ` of the experiments (Nemec & Zlajpah 1994 prints 0.997; see the module docs).
pub const XI: f64 = 0.8;
/// Damping ratio of the dominant pair the design gain is chosen for.
pub const ZETA: f64 = 0.5;
/// Force reference before the change, N.
pub const INITIAL_FORCE: f64 = 60.0;
/// Force reference from the change on, N.
pub const HELD_FORCE: f64 = 70.0;
/// Force reference of the test step, N.
pub const TEST_FORCE: f64 = 80.0;
/// Time of the stiffness change, ns.
pub const CHANGE_AT_NS: u64 = 2_000_000_000;
/// Time of the test step, ns.
pub const TEST_AT_NS: u64 = 3_000_000_000;
/// Duration of a rise run, ns.
pub const RISE_DURATION_NS: u64 = 5_000_000_000;
/// Duration of a fall or sweep run, ns.
pub const TEST_DURATION_NS: u64 = 4_500_000_000;
/// Stiffness factor of the rise (350 → 1400 N/rad).
pub const RISE_FACTOR: f64 = 4.0;
/// Stiffness factor of the fall (350 → 87.5 N/rad).
pub const FALL_FACTOR: f64 = 0.25;
/// `Σ0` of the variable forgetting factor, (N/s)².
pub const SIGMA0: f64 = 0.1;
/// Lower clamp of the forgetting factor.
pub const LAMBDA_MIN: f64 = 0.5;
/// Excitation threshold on the filtered velocity, rad/s.
pub const EXCITATION: f64 = 1e-3;
/// Settling band of the claims: ±5 % of `F_d`.
pub const BAND: f64 = 0.05;

/// The estimator of the experiments (see the module docs).
pub fn estimator_config() -> StiffnessEstimatorConfig<f64, 1> {
    let v = Vector1::new;
    StiffnessEstimatorConfig {
        forgetting: Forgetting::Variable { sigma0: v(SIGMA0), lambda_min: LAMBDA_MIN },
        ..StiffnessEstimatorConfig::nominal(v(NOMINAL_STIFFNESS), v(EXCITATION))
    }
}

/// A plant with its nominal design: the experiments run on it.
///
/// ```
/// use forcectl_sim::scenario::Riko106Plant;
/// use forcectl_sim::scenario::stiffness::{Experiment, XI};
/// let ex = Experiment::new(Riko106Plant::Printed, XI).unwrap();
/// let fall = ex.fall().unwrap();
/// let (nominal, adaptive) = (fall.nominal_step.metrics.rise_time.unwrap(), fall.adaptive_step.metrics.rise_time.unwrap());
/// assert!((adaptive / nominal - 1.0).abs() < 0.2);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// The plant.
    pub plant: Riko106Plant,
    /// The nominal design on it.
    pub design: LoopDesign,
}

impl Experiment {
    /// The nominal design on `plant`: PI zero `xi`, `K_f` at ζ = [`ZETA`],
    /// at 350 N/rad (two gain searches of the root-locus tools).
    pub fn new(plant: Riko106Plant, xi: f64) -> Result<Self, DesignError> {
        Ok(Self { plant, design: LoopDesign::new(&plant.step_plant(), NOMINAL_STIFFNESS, xi, ZETA)? })
    }

    /// A run of the protocol with stiffness factor `factor` at the change,
    /// with or without the test step.
    pub fn scenario(&self, gain_mode: GainMode, factor: f64, test_step: bool) -> AdaptiveScenario {
        let mut reference = vec![
            ReferenceStep { at_ns: 0, force: INITIAL_FORCE },
            ReferenceStep { at_ns: CHANGE_AT_NS, force: HELD_FORCE },
        ];
        if test_step {
            reference.push(ReferenceStep { at_ns: TEST_AT_NS, force: TEST_FORCE });
        }
        AdaptiveScenario {
            plant: self.plant.step_plant(),
            gain_mode,
            design: self.design,
            estimator: estimator_config(),
            reference,
            change: Some(StiffnessChange { at_ns: CHANGE_AT_NS, factor, mode: ChangeMode::ForceContinuous }),
            duration_ns: if test_step { TEST_DURATION_NS } else { RISE_DURATION_NS },
            max_command: 1e3,
            max_rate: 1e5,
            contact_threshold: 1.0,
            position_filter: match self.plant {
                Riko106Plant::Printed => None,
                Riko106Plant::Joint => Some(50.0),
            },
        }
    }

    /// The stiffness rise (Fig. 5): ×[`RISE_FACTOR`] at 2 s, held to 5 s.
    pub fn rise_scenario(&self, gain_mode: GainMode) -> AdaptiveScenario {
        self.scenario(gain_mode, RISE_FACTOR, false)
    }

    /// Runs the rise with both gains.
    pub fn rise(&self) -> Result<RiseOutcome, DesignError> {
        self.rise_with(RISE_FACTOR, GainMode::Adaptive)
    }

    /// The rise protocol with the stiffness multiplied by `factor` at the
    /// change, the fixed gain against a second run in `second` (the
    /// adaptive gain, or [`GainMode::Fixed`] to see the protocol with the
    /// adaptation switched off).
    pub fn rise_with(&self, factor: f64, second: GainMode) -> Result<RiseOutcome, DesignError> {
        let fixed = run_adaptive(&self.scenario(GainMode::Fixed, factor, false))?;
        let adaptive = run_adaptive(&self.scenario(second, factor, false))?;
        let change_s = CHANGE_AT_NS as f64 * 1e-9;
        let seconds = ((RISE_DURATION_NS - CHANGE_AT_NS) / 1_000_000_000) as usize;
        let fixed_losses_per_second =
            (0..seconds).map(|k| fixed.losses_in(change_s + k as f64, change_s + k as f64 + 1.0)).collect();
        let adaptive_settle_s = adaptive.within_band_after(change_s, BAND);
        Ok(RiseOutcome {
            plant: self.plant,
            design: self.design,
            fixed,
            adaptive,
            fixed_losses_per_second,
            adaptive_settle_s,
        })
    }

    /// Runs the protocol with the test step: nominal, fixed and adaptive.
    pub fn change(&self, factor: f64) -> Result<ChangeOutcome, DesignError> {
        let nominal = run_adaptive(&self.scenario(GainMode::Fixed, 1.0, true))?;
        let fixed = run_adaptive(&self.scenario(GainMode::Fixed, factor, true))?;
        let adaptive = run_adaptive(&self.scenario(GainMode::Adaptive, factor, true))?;
        Ok(ChangeOutcome {
            plant: self.plant,
            factor,
            design: self.design,
            nominal_step: TestStep::of(&nominal).ok_or_else(no_metrics)?,
            fixed_step: TestStep::of(&fixed).ok_or_else(no_metrics)?,
            adaptive_step: TestStep::of(&adaptive).ok_or_else(no_metrics)?,
            nominal,
            fixed,
            adaptive,
        })
    }

    /// The stiffness fall: ×[`FALL_FACTOR`] at 2 s, test step at 3 s.
    pub fn fall(&self) -> Result<ChangeOutcome, DesignError> {
        self.change(FALL_FACTOR)
    }

    /// The design loop at stiffness `k_se` (N/rad) and gain `gain` (rad/N).
    pub fn loop_point(&self, k_se: f64, gain: f64) -> Result<LoopPoint, DesignError> {
        let lp = ForceLoop::new(design_tf(&self.plant.step_plant(), k_se)?, k_se, self.design.xi)?;
        let poles = lp.poles(gain)?;
        Ok(LoopPoint { radius: spectral_radius(&poles), zeta: lp.dominant_damping(gain)?, poles })
    }

    /// Runs the protocol for each factor with both gains (no nominal run).
    pub fn sweep(&self, factors: &[f64]) -> Result<Vec<SweepRow>, DesignError> {
        factors
            .iter()
            .map(|&factor| {
                let fixed = run_adaptive(&self.scenario(GainMode::Fixed, factor, true))?;
                let adaptive = run_adaptive(&self.scenario(GainMode::Adaptive, factor, true))?;
                let fixed = TestStep::of(&fixed).ok_or_else(no_metrics)?;
                let adaptive = TestStep::of(&adaptive).ok_or_else(no_metrics)?;
                let stiffness = NOMINAL_STIFFNESS * factor;
                Ok(SweepRow {
                    factor,
                    stiffness,
                    fixed_loop: self.loop_point(stiffness, fixed.final_gain)?,
                    adaptive_loop: self.loop_point(stiffness, adaptive.final_gain)?,
                    fixed,
                    adaptive,
                })
            })
            .collect()
    }
}

/// Fixed and adaptive runs of the rise, with what the claims look at.
#[derive(Clone, Debug, PartialEq)]
pub struct RiseOutcome {
    /// The plant.
    pub plant: Riko106Plant,
    /// The design both runs use.
    pub design: LoopDesign,
    /// The fixed-gain run.
    pub fixed: AdaptiveResult,
    /// The adaptive run.
    pub adaptive: AdaptiveResult,
    /// Contact losses of the fixed gain in each whole second after the change.
    pub fixed_losses_per_second: Vec<usize>,
    /// Time after the change from which the adaptive force stays within
    /// ±[`BAND`] of `F_d`, s.
    pub adaptive_settle_s: Option<f64>,
}

/// Metrics of the test step of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestStep {
    /// Step metrics of the force from [`HELD_FORCE`] to [`TEST_FORCE`]
    /// (±2 % settling band).
    pub metrics: StepMetrics,
    /// Contact losses from the change to the end.
    pub losses_after_change: usize,
    /// Contact losses in the whole run.
    pub losses: usize,
    /// The gain at the end, rad/N.
    pub final_gain: f64,
    /// The estimate at the end, N/rad (NaN for a fixed gain).
    pub final_estimate: f64,
}

impl TestStep {
    fn of(r: &AdaptiveResult) -> Option<Self> {
        let (t0, end) = (TEST_AT_NS as f64 * 1e-9, f64::INFINITY);
        Some(Self {
            metrics: r.response(t0, end, HELD_FORCE, TEST_FORCE, 0.02)?,
            losses_after_change: r.losses_in(CHANGE_AT_NS as f64 * 1e-9, end),
            losses: r.contact_losses(),
            final_gain: r.last("gain_rad_per_n"),
            final_estimate: r.last("estimate_n_per_rad"),
        })
    }
}

/// The nominal run and the fixed and adaptive runs after a stiffness change,
/// each with its test step.
#[derive(Clone, Debug, PartialEq)]
pub struct ChangeOutcome {
    /// The plant.
    pub plant: Riko106Plant,
    /// The stiffness factor.
    pub factor: f64,
    /// The design.
    pub design: LoopDesign,
    /// The fixed gain without a change (the design's own response).
    pub nominal: AdaptiveResult,
    /// Its test step.
    pub nominal_step: TestStep,
    /// The fixed gain after the change.
    pub fixed: AdaptiveResult,
    /// Its test step.
    pub fixed_step: TestStep,
    /// The adaptive gain after the change.
    pub adaptive: AdaptiveResult,
    /// Its test step.
    pub adaptive_step: TestStep,
}

/// Why a test step has no metrics: the run ended before it.
fn no_metrics() -> DesignError {
    DesignError::NotInRange { what: "test step", lo: TEST_AT_NS as f64 * 1e-9, hi: TEST_DURATION_NS as f64 * 1e-9 }
}

/// The closed-loop poles of the design loop at one stiffness and gain.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopPoint {
    /// Largest closed-loop pole modulus.
    pub radius: f64,
    /// Damping ratio of the dominant complex pair (1 if all poles are real).
    pub zeta: f64,
    /// The poles, by decreasing modulus.
    pub poles: Vec<C64>,
}

/// One stiffness of the sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRow {
    /// Stiffness over the nominal one.
    pub factor: f64,
    /// The stiffness after the change, N/rad.
    pub stiffness: f64,
    /// The fixed gain's test step.
    pub fixed: TestStep,
    /// The adaptive gain's test step.
    pub adaptive: TestStep,
    /// The design loop at the fixed gain and the true stiffness.
    pub fixed_loop: LoopPoint,
    /// The design loop at the adapted gain (the last of the run) and the
    /// true stiffness.
    pub adaptive_loop: LoopPoint,
}

/// The factors of the sweep: 0.1 to 10, logarithmically, 9 points.
pub const SWEEP_FACTORS: [f64; 9] = [0.1, 0.1778, 0.3162, 0.5623, 1.0, 1.778, 3.162, 5.623, 10.0];
