//! Pérez-Ubeda et al. 2020 §6.1 (Fig. 6–8): the three inner loops along a lateral stroke,
//! on the polymer plate and on aluminium.
//!
//! # What runs
//!
//! - **Loops** ([`Loop::SECTION_6_1`]): absolute and incremental position
//!   by the Jacobian inverse (`K̃ = J⁻ᵀ K_pq J⁻¹`, `K_pq = 0.01 K_q`), and
//!   the velocity loop with the integral of eq. 25 by the Jacobian
//!   transpose ([`Loop::Velocity`]).
//! - **Law**: the proportional law of §6.1 ("we used a proportional force
//!   controller"). On the velocity loop, the P law of Table 6 (`K_pf` =
//!   0.001 (m/s)/N): eq. 25's integral makes the loop type 1, so P alone
//!   holds `F_d`. On the position loops a P law alone cannot: a stable
//!   gain is small (`K_pf` = 1e-4 m/N, loop gain `K̃_zz,eff K_pf` ≈ 0.04)
//!   and leaves `K_pf/(K_pf + C_zz) F_d` ≈ 0.2 N (Tables 2–3; see
//!   `tests/perez_ubeda2020_inner_loops.rs`). They get the P law plus the constant
//!   feed-forward that gives `F_d` at the start of the stroke on the
//!   programmed surface, as a user tunes it on the robot (§6.2.2's constant
//!   FF): eq. 53, `FF = C_zz(q₀)` (the loop's compliance along z at the
//!   start pose), for the incremental loop; eq. 45 with the programmed
//!   surface, `FF = C_zz(q₀) + 1/k_e`, for the absolute one.
//! - **Plate**: [`Material::POLYMER`] and [`Material::ALUMINIUM`] as the
//!   simulator defines them, the surface where the path is programmed
//!   ([`InnerProtocol::plate_height`] moves it). [`plate_sensitivity`]
//!   moves it by ±0.5 mm under the position loops: the absolute loop's
//!   force follows (eq. 41–44: `x_e` enters), the incremental loop's does
//!   not (eq. 49–52).
//! - **Stroke**: along +y from [`InnerProtocol::stroke`]'s start to y =
//!   0.28 m, where eq. 12's `K_z` has fallen from 198 kN/m (y = 0) to
//!   111 kN/m and the Jacobian-inverse loop's `1/C_zz` from 408 to
//!   310 N/m. At 1 mm/s: the friction on the slow stroke is below the
//!   contact model's slip speed (1 mm/s), where it is viscous-like; faster
//!   strokes excite a friction-driven vibration of the contact at about
//!   40 Hz (Pérez-Ubeda et al.'s strokes took 150 s and more).
//!
//! [`Material::POLYMER`]: crate::env::geometry::Material::POLYMER
//! [`Material::ALUMINIUM`]: crate::env::geometry::Material::ALUMINIUM

use forcectl::OuterLawConfig;
use rayon::prelude::*;

use super::{Loop, Stroke, Surface, Ur3, Ur3Error, limits, on_normal, run};
use crate::env::geometry::Material;
use crate::metrics::ForceMetrics;
use crate::robot::ur3;
use crate::scenario::task::{Outcome, TaskResult};

/// The plates of §6.1: name and material.
pub const PLATES: [(&str, Material); 2] = [("polymer", Material::POLYMER), ("aluminium", Material::ALUMINIUM)];

/// The parameters of the §6.1 experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InnerProtocol {
    /// The lateral stroke.
    pub stroke: Stroke,
    /// Height of the real plate relative to the programmed surface, m.
    pub plate_height: f64,
    /// `K_pf` of the position loops, m/N.
    pub kp_position: f64,
    /// `K_pf` of the velocity loop, (m/s)/N.
    pub kp_velocity: f64,
    /// The reference, N.
    pub force_ref: f64,
    /// Segments the stroke is cut into for the force profile.
    pub segments: usize,
}

impl InnerProtocol {
    /// The whole stroke, y = 0.04 → 0.28 m at 1 mm/s (240 s; `K_z` from
    /// 195 to 111 kN/m), the plate where it is programmed, 5 N, six
    /// segments.
    pub const fn full() -> Self {
        Self {
            stroke: Stroke { from: 0.04, to: 0.28, speed: 0.001 },
            plate_height: 0.0,
            kp_position: 1e-4,
            kp_velocity: 1e-3,
            force_ref: 5.0,
            segments: 6,
        }
    }

    /// The end of the stroke only, y = 0.16 → 0.28 m (120 s), where `K_z`
    /// falls from 158 to 111 kN/m; four segments.
    pub const fn quick() -> Self {
        Self { stroke: Stroke { from: 0.16, to: 0.28, speed: 0.001 }, segments: 4, ..Self::full() }
    }

    /// The law of loop `l` on `material` (see the module docs).
    pub fn law(&self, ur3: &Ur3, l: Loop, material: &Material) -> Result<OuterLawConfig<f64, 6>, Ur3Error> {
        let q0 = ur3.joints(self.stroke.from, ur3::STROKE_Z)?;
        let c = ur3.compliance_z(l, &q0);
        let lim = limits(l);
        Ok(match l {
            Loop::Velocity => OuterLawConfig::p(on_normal(self.kp_velocity), lim),
            Loop::VelocityP => OuterLawConfig::p_ff(on_normal(self.kp_velocity), on_normal(c), lim),
            Loop::Incremental => OuterLawConfig::p_ff(on_normal(self.kp_position), on_normal(c), lim),
            Loop::Absolute => {
                OuterLawConfig::p_ff(on_normal(self.kp_position), on_normal(c + 1.0 / material.stiffness), lim)
            }
        })
    }
}

/// The force over one part of the stroke.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// The TCP's y in the middle of the segment, m.
    pub y: f64,
    /// Eq. 12's `K_z` there, N/m.
    pub kz: f64,
    /// The loop's active stiffness along z there, `1/C_zz`, N/m.
    pub active_k: f64,
    /// Mean of the normal force over the segment, N.
    pub mean: f64,
    /// Its standard deviation, N.
    pub std: f64,
}

/// One run of §6.1.
#[derive(Clone, Debug)]
pub struct InnerRun {
    /// The loop.
    pub l: Loop,
    /// The plate's name.
    pub plate: &'static str,
    /// The record.
    pub result: TaskResult,
    /// Metrics over the stroke (`None` if the stroke never started).
    pub metrics: Option<ForceMetrics>,
    /// The force along the stroke, in segments of equal length (empty if it
    /// never started).
    pub segments: Vec<Segment>,
}

impl InnerRun {
    /// Whether the task ran to its end.
    pub fn completed(&self) -> bool {
        self.result.outcome == Outcome::Completed
    }

    /// `(last − first)/first` of the segment means.
    pub fn drift(&self) -> Option<f64> {
        let (a, b) = (self.segments.first()?, self.segments.last()?);
        Some((b.mean - a.mean) / a.mean)
    }

    /// The largest `|mean − F_d|/F_d` of the segments.
    pub fn worst_segment_error(&self, force_ref: f64) -> Option<f64> {
        self.segments.iter().map(|s| (s.mean - force_ref).abs() / force_ref).reduce(f64::max)
    }
}

/// The stroke of `r` cut into `n` segments of equal duration.
pub fn segments(r: &TaskResult, n: usize) -> Vec<Segment> {
    let Some((t0, t1)) = r.stroke() else { return Vec::new() };
    if n == 0 || t1 <= t0 {
        return Vec::new();
    }
    let d = (t1 - t0) / n as f64;
    let mid = |col: &str, a: f64, b: f64| {
        let (_, v) = r.window(col, a, b);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    (0..n)
        .filter_map(|i| {
            let (a, b) = (t0 + i as f64 * d, t0 + (i + 1) as f64 * d);
            let (_, f) = r.window("force_n", a, b);
            if f.is_empty() {
                return None;
            }
            let mean = f.iter().sum::<f64>() / f.len() as f64;
            let std = (f.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / f.len() as f64).sqrt();
            Some(Segment {
                y: mid("y_m", a, b),
                kz: mid("kz_n_per_m", a, b),
                active_k: mid("active_k_n", a, b),
                mean,
                std,
            })
        })
        .collect()
}

/// The six runs of §6.1 (loops × plates, in [`Loop::SECTION_6_1`] ×
/// [`PLATES`] order, plates inner), in parallel.
pub fn run_inner(ur3: &Ur3, p: &InnerProtocol) -> Result<Vec<InnerRun>, Ur3Error> {
    let jobs: Vec<(usize, Loop, usize)> = Loop::SECTION_6_1
        .iter()
        .enumerate()
        .flat_map(|(i, &l)| (0..PLATES.len()).map(move |j| (i * PLATES.len() + j, l, j)))
        .collect();
    jobs.into_par_iter()
        .map(|(k, l, j)| {
            let (plate, material) = PLATES[j];
            let surface = Surface { height: p.plate_height, ..Surface::nominal(material) };
            let result = run(ur3, l, p.law(ur3, l, &material)?, p.force_ref, &surface, &p.stroke, 100 + k as u64)?;
            Ok(InnerRun {
                l,
                plate,
                metrics: result.tracking_metrics(super::PICK_BAND),
                segments: segments(&result, p.segments),
                result,
            })
        })
        .collect()
}

/// The mean force of loop `l` (with its §6.1 law) on the polymer plate at
/// each of `heights` (m, relative to the programmed surface), over a 5 mm
/// stroke at 1 mm/s from y = `p.stroke.from`.
pub fn plate_sensitivity(ur3: &Ur3, p: &InnerProtocol, l: Loop, heights: &[f64]) -> Result<Vec<(f64, f64)>, Ur3Error> {
    let stroke = Stroke { to: p.stroke.from + 0.005, ..p.stroke };
    let material = Material::POLYMER;
    let law = p.law(ur3, l, &material)?;
    heights
        .par_iter()
        .map(|&h| {
            let surface = Surface { height: h, ..Surface::nominal(material) };
            let r = run(ur3, l, law, p.force_ref, &surface, &stroke, 150)?;
            Ok((h, r.tracking_metrics(super::PICK_BAND).map_or(f64::NAN, |m| m.mean)))
        })
        .collect()
}

/// The P velocity loop of eq. 55 ([`Loop::VelocityP`]) approaching the
/// polymer plate at the approach speed of the P law `K_pf =
/// p.kp_velocity` for `seconds`: against the plate it pushes with `K_pẋ v`
/// (eq. 56), 0.08 N at 2 mm/s, and never reaches the 1 N contact
/// threshold (unless the impact itself does, and then the re-approach
/// rests at half of that). Returns the record and the phase machine's
/// approach and re-approach speeds, m/s.
pub fn p_velocity_stall(ur3: &Ur3, p: &InnerProtocol, seconds: f64) -> Result<(TaskResult, f64, f64), Ur3Error> {
    velocity_stall(ur3, p, seconds, Loop::VelocityP)
}

/// [`p_velocity_stall`] on the velocity loop `l`: with [`Loop::Velocity`]
/// (eq. 25's integral) the same approach pushes on to the contact
/// threshold and the stroke starts.
pub fn velocity_stall(ur3: &Ur3, p: &InnerProtocol, seconds: f64, l: Loop) -> Result<(TaskResult, f64, f64), Ur3Error> {
    let stroke = Stroke { to: p.stroke.from + 0.001, ..p.stroke };
    let law = OuterLawConfig::p(on_normal(p.kp_velocity), limits(l));
    let mut cfg = super::task_config(l, law, p.force_ref, &stroke);
    cfg.timeout = seconds;
    let (mut cell, interface) = ur3.cell(l, &Surface::nominal(Material::POLYMER), stroke.from, 1)?;
    let task = crate::scenario::task::ContactTask::new(cfg, stroke.line(), interface, &cell)?;
    Ok((task.run(&mut cell), cfg.phases.approach_speed, cfg.phases.reapproach_speed))
}
