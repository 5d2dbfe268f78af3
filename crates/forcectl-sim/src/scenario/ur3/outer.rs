//! Pérez-Ubeda et al. 2020 §6.2 (Fig. 9–10, Tables 6–7): the outer laws on the velocity
//! loop.
//!
//! # What runs
//!
//! P, PV, PD, PI, PIV and P+FF (Table 1) with Table 6's gains, on the
//! velocity loop with eq. 25's integral by the Jacobian transpose
//! ([`Loop::Velocity`]), the ball probe on the polymer plate, 5 N, along
//! y = 0 → 0.12 m at 2 mm/s (60 s).
//!
//! # The gains, and what they mean here
//!
//! `u` is a velocity (m/s), so `K_pf` = 0.001 is (m/s)/N, `K_if` = 0.0001
//! (m/s)/(N s), `K_vf` = 0.03 (m/s)/(m/s) and `FF` = 1e-6 (m/s)/N on `f_d`
//! — used as printed. On this loop the force responds to `u` through the
//! integral stiffness `K_iẋ` = 1000 N/m in series with the plate, so the P
//! loop's time constant is `1/(K_pf k)` ≈ 1 s, and `K_if/K_pf` puts the PI
//! zero at 0.1 rad/s. The paper's numbers themselves say the UR3's loop
//! integrates: by eq. 59 a P velocity loop with `K_pf` = 0.001 holds
//! `K_pẋ K_pf/(1 + K_pẋ K_pf) f_d`, so Table 6's 0.13 % error for P needs
//! `K_pẋ` ≈ 7.3·10⁵ N s/m, and by eq. 63 the zero-error feed-forward is
//! `FF = 1/K_pẋ`: 1e-6 means `K_pẋ` = 10⁶ N s/m. Two independent numbers,
//! one loop with an enormous low-frequency velocity gain: an integrator.
//! (On the simulated P velocity loop, `K_pẋ` = 40 N s/m, the same P law
//! holds 0.19 N.)
//!
//! The derivative gain of PD is the exception. Read as printed, `K_df` =
//! 0.03 (m/s)/(N/s) on `de/dt` is a derivative time `K_df/K_pf` of 30 s
//! and turns the sensor's 0.1 N noise, differentiated at 8 ms, into
//! velocity commands of ±0.5 m/s: the run bounces off the plate
//! ([`Derivative::AsPrinted`]). The paper reports PD only somewhat worse
//! than P ("peaks up to 34 % higher"). Read as the gain on the per-sample
//! difference `e(k) − e(k−1)` (`K_df T` on `de/dt`, a derivative time of
//! 0.24 s; [`Derivative::PerSample`]) it is; that is our PD of Table 6.

use forcectl::OuterLawConfig;
use rayon::prelude::*;

use super::paper::{TABLE6, Table6Row};
use super::{Loop, PERIOD, Stroke, Surface, Ur3, Ur3Error, limits, on_normal, run};
use crate::env::geometry::Material;
use crate::metrics::{ForceMetrics, GainKnowledge, ImpactMetrics, ScoringRule, TABLE7_WEIGHTS, weighted_total};
use crate::scenario::task::TaskResult;

/// The outer laws of Table 6, in its order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Law {
    /// Proportional.
    P,
    /// Proportional with velocity feedback (eq. 7).
    Pv,
    /// Proportional-derivative (eq. 6).
    Pd,
    /// Proportional-integral.
    Pi,
    /// Proportional-integral with velocity feedback (eq. 9).
    Piv,
    /// Proportional with feed-forward (eq. 10).
    PFf,
}

/// How PD's printed `K_df` is read (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Derivative {
    /// On the per-sample difference of the error: `K_d = K_df T` on `de/dt`.
    PerSample,
    /// On `de/dt` as printed: `K_d = K_df`.
    AsPrinted,
}

impl Law {
    /// Table 6's order.
    pub const ALL: [Law; 6] = [Law::P, Law::Pv, Law::Pd, Law::Pi, Law::Piv, Law::PFf];

    /// Table 6's name.
    pub const fn name(self) -> &'static str {
        self.row().law
    }

    /// A file-name tag.
    pub const fn tag(self) -> &'static str {
        match self {
            Law::P => "p",
            Law::Pv => "pv",
            Law::Pd => "pd",
            Law::Pi => "pi",
            Law::Piv => "piv",
            Law::PFf => "p_ff",
        }
    }

    /// The law's row of Table 6.
    pub const fn row(self) -> &'static Table6Row {
        &TABLE6[self as usize]
    }

    /// What its gains need to be known (Table 7's last criterion): the
    /// feed-forward needs the inner loop's gain (eq. 63).
    pub const fn knowledge(self) -> GainKnowledge {
        match self {
            Law::PFf => GainKnowledge::InnerLoop,
            _ => GainKnowledge::None,
        }
    }

    /// The law with Table 6's gains for a velocity loop.
    pub fn config(self, derivative: Derivative) -> OuterLawConfig<f64, 6> {
        let r = self.row();
        let (kp, lim) = (on_normal(r.kpf), limits(Loop::Velocity));
        match self {
            Law::P => OuterLawConfig::p(kp, lim),
            Law::Pv => OuterLawConfig::pv(kp, on_normal(r.kvf), lim),
            Law::Pd => {
                let kd = match derivative {
                    Derivative::PerSample => r.kvf * PERIOD,
                    Derivative::AsPrinted => r.kvf,
                };
                OuterLawConfig::pd(kp, on_normal(kd), lim)
            }
            Law::Pi => OuterLawConfig::pi(kp, on_normal(r.kif), lim),
            Law::Piv => OuterLawConfig::piv(kp, on_normal(r.kif), on_normal(r.kvf), lim),
            Law::PFf => OuterLawConfig::p_ff(kp, on_normal(r.ff), lim),
        }
    }
}

/// The parameters of the §6.2 experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OuterProtocol {
    /// The stroke.
    pub stroke: Stroke,
    /// The plate.
    pub material: Material,
    /// The reference, N.
    pub force_ref: f64,
}

impl OuterProtocol {
    /// y = 0 → 0.12 m at 2 mm/s on the polymer plate, 5 N.
    pub const fn full() -> Self {
        Self { stroke: Stroke { from: 0.0, to: 0.12, speed: 0.002 }, material: Material::POLYMER, force_ref: 5.0 }
    }

    /// y = 0 → 0.06 m (30 s).
    pub const fn quick() -> Self {
        Self { stroke: Stroke { from: 0.0, to: 0.06, speed: 0.002 }, ..Self::full() }
    }
}

/// One run of §6.2.
#[derive(Clone, Debug)]
pub struct OuterRun {
    /// The law.
    pub law: Law,
    /// How PD's gain was read (irrelevant for the other laws).
    pub derivative: Derivative,
    /// The record.
    pub result: TaskResult,
    /// Metrics over the stroke (`None` if it never started).
    pub metrics: Option<ForceMetrics>,
    /// From the first contact to the start of the stroke, ±0.5 N band.
    pub impact: Option<ImpactMetrics>,
}

impl OuterRun {
    /// Our Table 7 points for the run ([`ScoringRule::DOCUMENTED`]).
    pub fn points(&self) -> Option<[u8; 7]> {
        self.metrics.map(|m| ScoringRule::DOCUMENTED.score(&m, self.law.knowledge()))
    }

    /// Their total with [`TABLE7_WEIGHTS`].
    pub fn total(&self) -> Option<f64> {
        self.points().map(|p| weighted_total(&p, &TABLE7_WEIGHTS))
    }
}

/// Table 6's six laws (PD per sample), then PD as printed, in parallel.
pub fn run_outer(ur3: &Ur3, p: &OuterProtocol) -> Result<Vec<OuterRun>, Ur3Error> {
    let mut jobs: Vec<(Law, Derivative)> = Law::ALL.iter().map(|&l| (l, Derivative::PerSample)).collect();
    jobs.push((Law::Pd, Derivative::AsPrinted));
    let surface = Surface::nominal(p.material);
    jobs.into_par_iter()
        .map(|(law, derivative)| {
            let result = run(ur3, Loop::Velocity, law.config(derivative), p.force_ref, &surface, &p.stroke, 200)?;
            Ok(OuterRun {
                law,
                derivative,
                metrics: result.tracking_metrics(super::PICK_BAND),
                impact: result.impact_metrics(0.5),
                result,
            })
        })
        .collect()
}

/// The points our rule gives Table 6's rows, with the run length
/// [`TABLE6_ASSUMED_DURATION_S`](super::paper::TABLE6_ASSUMED_DURATION_S).
pub fn paper_points() -> [[u8; 7]; 6] {
    let d = super::paper::TABLE6_ASSUMED_DURATION_S;
    Law::ALL.map(|l| ScoringRule::DOCUMENTED.score(&l.row().metrics(d), l.knowledge()))
}
