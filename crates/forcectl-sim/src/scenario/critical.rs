//! The root-locus design checked in the time domain: the force step of
//! [`run_step`] at a fixed gain just below and above the computed critical
//! gain (Nemec & Zlajpah 1994 §2.1, Fig. 2).

use super::adaptive::{NOMINAL_STIFFNESS, Riko106Plant, design_tf};
use super::step::{StepResult, StepScenario, run_step};
use crate::design::{DesignError, ForceLoop, GainSearch};

/// Force reference of the check, N (the deburring force of Nemec & Zlajpah 1994 §4).
pub const FORCE: f64 = 70.0;
/// Duration of the check, ns.
pub const DURATION_NS: u64 = 4_000_000_000;

/// The force step at `factor` times the critical gain.
#[derive(Clone, Debug, PartialEq)]
pub struct CriticalCheck {
    /// The plant.
    pub plant: Riko106Plant,
    /// The PI zero.
    pub xi: f64,
    /// The critical gain of the design model at 350 N/rad, rad/N.
    pub critical_gain: f64,
    /// The gain run, over the critical gain.
    pub factor: f64,
    /// The run.
    pub result: StepResult,
    /// Half the peak-to-peak force over the second second, N.
    pub early_amplitude: f64,
    /// Half the peak-to-peak force over the last second, N.
    pub late_amplitude: f64,
    /// Contact losses in the last second.
    pub late_losses: usize,
}

impl CriticalCheck {
    /// Stayed bounded: the oscillation decays from the second to the last
    /// second, no contact loss in the last second, the force below 10 F_d.
    pub fn bounded(&self) -> bool {
        self.late_amplitude < self.early_amplitude && self.late_losses == 0 && self.result.max_force < 10.0 * FORCE
    }

    /// Bounces: the contact is still lost in the last second (a limit cycle).
    pub fn bounces(&self) -> bool {
        self.late_losses > 0
    }
}

fn amplitude(f: &[f64]) -> f64 {
    let (lo, hi) = f.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    if f.is_empty() { 0.0 } else { (hi - lo) / 2.0 }
}

/// Runs a [`FORCE`] N step on `plant` for [`DURATION_NS`] at `factor` times
/// the critical gain that the design tools give for the plant's design model
/// at 350 N/rad and PI zero `xi`.
pub fn critical_check(plant: Riko106Plant, xi: f64, factor: f64) -> Result<CriticalCheck, DesignError> {
    let step_plant = plant.step_plant();
    let lp = ForceLoop::new(design_tf(&step_plant, NOMINAL_STIFFNESS)?, NOMINAL_STIFFNESS, xi)?;
    let critical_gain = lp.critical_gain(&GainSearch::default())?;
    let sc = StepScenario {
        plant: step_plant,
        stiffness: NOMINAL_STIFFNESS,
        gain: factor * critical_gain,
        xi,
        force_ref: FORCE,
        duration_ns: DURATION_NS,
        ..StepScenario::riko106()
    };
    let result = run_step(&sc)?;
    let t = result.trace.column("time_s").unwrap_or_default();
    let f = result.trace.column("force_n").unwrap_or_default();
    let end = DURATION_NS as f64 * 1e-9;
    let window = |a: f64, b: f64| -> Vec<f64> {
        t.iter().zip(f).filter(|&(&tk, _)| tk >= a && tk < b).map(|(_, &v)| v).collect()
    };
    let early_amplitude = amplitude(&window(1.0, 2.0));
    let late_amplitude = amplitude(&window(end - 1.0, end));
    // Losses are counted by the run; the trace's contact flag gives the
    // losses of the last second at the main-tick resolution.
    let flags: Vec<bool> = t
        .iter()
        .zip(result.trace.column("contact").unwrap_or_default())
        .filter(|&(&tk, _)| tk >= end - 1.0)
        .map(|(_, &c)| c > 0.5)
        .collect();
    let late_losses = crate::metrics::contact_losses(flags);
    Ok(CriticalCheck { plant, xi, critical_gain, factor, result, early_amplitude, late_amplitude, late_losses })
}

/// The smallest factor over the design model's critical gain at which the
/// time-domain run of `plant` [`bounces`](CriticalCheck::bounces), by
/// bisection between `lo` (must not bounce) and `hi` (must bounce) to a
/// bracket of width `tol`; `None` if `lo` bounces or `hi` does not.
pub fn bounce_threshold(plant: Riko106Plant, xi: f64, lo: f64, hi: f64, tol: f64) -> Result<Option<f64>, DesignError> {
    let (mut lo, mut hi) = (lo, hi);
    if critical_check(plant, xi, lo)?.bounces() || !critical_check(plant, xi, hi)?.bounces() {
        return Ok(None);
    }
    // At most log2((hi − lo)/tol) runs.
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if critical_check(plant, xi, mid)?.bounces() { hi = mid } else { lo = mid }
    }
    Ok(Some(hi))
}
