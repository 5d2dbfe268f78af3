//! Pérez-Ubeda et al. 2020 §6.3 (Fig. 11–12, Table 8): polishing with the flexible pad at
//! 5 N and 10 N under PIV, and without force control.
//!
//! # What runs
//!
//! - **Tool**: the ball with [`Pad::POLISHING`] in series (1·10⁴ N/m, the
//!   rubber base and buffing pad).
//! - **Plate**: aluminium ([`Material::ALUMINIUM`], `μ` = 0.6), whose real
//!   surface is not where the program assumes it: 1 mm lower at the start of
//!   the stroke and falling by another 1 mm over its 0.2 m (a 0.29° tilt)
//!   — ASSUMED, of the order of a plate's thickness tolerance plus the
//!   pad's, and of its clamping (ISO 2768-m allows ±0.5 mm on 120–400 mm).
//! - **With force control**: PIV with Table 6's gains on the velocity loop
//!   ([`Loop::Velocity`]), `F_d` = 5 N and 10 N, the task of the
//!   [module](super) along y = 0 → 0.2 m at 2 mm/s (100 s).
//! - **Without force control**: the same robot and loop (the absolute
//!   Jacobian-transpose loop that the velocity interface drives) follows
//!   the path set at the depth where the force would be 5 N on the nominal
//!   surface ([`pressing_depth`]): down from the start pose at 2 mm/s, 1 s
//!   at rest, the stroke with the same profile, 0.5 s at its end.

use rayon::prelude::*;

use super::outer::{Derivative, Law};
use super::{Loop, PERIOD, START_HEIGHT, Stroke, Surface, Ur3, Ur3Error, run};
use crate::env::geometry::{Material, Pad, series};
use crate::metrics::ForceMetrics;
use crate::robot::{Command, UR3_CARTESIAN_STIFFNESS};
use crate::scenario::task::{Outcome, Path, SpeedProfile, TASK_COLUMNS, TaskEvent, TaskEventKind, TaskResult};
use crate::trace::Trace;

/// The parameters of the §6.3 experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolishProtocol {
    /// The stroke.
    pub stroke: Stroke,
    /// The real plate and the pad.
    pub surface: Surface,
    /// The references with force control, N.
    pub forces: [f64; 2],
    /// The reference the position-only program is set for, N.
    pub uncontrolled_force: f64,
}

impl PolishProtocol {
    /// y = 0 → 0.2 m at 2 mm/s, the tilted plate of the module docs.
    pub const fn full() -> Self {
        Self {
            stroke: Stroke { from: 0.0, to: 0.2, speed: 0.002 },
            surface: Surface { material: Material::ALUMINIUM, pad: Some(Pad::POLISHING), height: -1e-3, slope: -5e-3 },
            forces: [5.0, 10.0],
            uncontrolled_force: 5.0,
        }
    }

    /// y = 0 → 0.1 m (50 s), the same plate.
    pub const fn quick() -> Self {
        Self { stroke: Stroke { from: 0.0, to: 0.1, speed: 0.002 }, ..Self::full() }
    }
}

/// What a polishing run does along the normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Polish {
    /// PIV at this reference, N.
    Controlled(f64),
    /// Position only, set for this force on the nominal surface, N.
    Uncontrolled(f64),
}

impl Polish {
    /// The reference, N.
    pub const fn force_ref(self) -> f64 {
        match self {
            Polish::Controlled(f) | Polish::Uncontrolled(f) => f,
        }
    }

    /// Table 8's label: `"5"`, `"10"`, `"w/o"`.
    pub fn label(self) -> String {
        match self {
            Polish::Controlled(f) => format!("{f}"),
            Polish::Uncontrolled(_) => "w/o".into(),
        }
    }
}

/// One polishing run.
#[derive(Clone, Debug)]
pub struct PolishRun {
    /// What it did.
    pub kind: Polish,
    /// The record.
    pub result: TaskResult,
    /// Metrics over the stroke.
    pub metrics: Option<ForceMetrics>,
}

/// The depth below the nominal surface at which the absolute
/// Jacobian-transpose loop, at rest, presses with `force` on `surface`'s
/// material and pad: `force (1/K_px,zz + 1/k)`, `k` the contact stiffness
/// (material and pad in series). With link encoders the joint springs are
/// inside the loop and add no compliance at rest.
pub fn pressing_depth(surface: &Surface, force: f64) -> f64 {
    let k = match surface.pad {
        Some(p) => series(surface.material.stiffness, p.stiffness),
        None => surface.material.stiffness,
    };
    force * (1.0 / UR3_CARTESIAN_STIFFNESS[2] + 1.0 / k)
}

/// The position-only program (see the module docs) on `surface`, set
/// `depth` below the nominal surface, sensor seed `seed`. The record has
/// [`TASK_COLUMNS`] (phase 0, no law: `u_n` and `gain_scale` 0, the
/// command the target's depth below the nominal surface) and the path's
/// start and end as events.
pub fn position_only(
    ur3: &Ur3,
    surface: &Surface,
    stroke: &Stroke,
    depth: f64,
    force_ref: f64,
    seed: u64,
) -> Result<TaskResult, Ur3Error> {
    let (mut cell, _) = ur3.cell(Loop::Velocity, surface, stroke.from, seed)?;
    let profile = SpeedProfile { speed: stroke.speed, acceleration: 0.1 };
    let line = stroke.line();
    let length = line.length();
    let mut trace = Trace::new(&TASK_COLUMNS);
    let mut events = Vec::new();
    let (mut z, mut s, mut v) = (START_HEIGHT, 0.0, 0.0);
    let (mut dwell, mut moving, mut ended) = (0usize, false, false);
    let (rest, after) = ((1.0 / PERIOD).round() as usize, (0.5 / PERIOD).round() as usize);
    let mut tick = 0u64;
    loop {
        let t = tick as f64 * PERIOD;
        let x = cell.arm().tcp_pose();
        let w = cell.measured_wrench();
        let true_f = cell.wrench()[2];
        let mut plan = line.pose(s);
        plan.translation.z += z;
        let rot = forcectl_model::pose_error(&plan, &x);
        let q = cell.arm().link_position();
        let kx =
            forcectl_model::stiffness::cartesian_stiffness_at(&ur3.arm.chain, &q, &ur3.arm.params.stiffness_matrix())
                .map_or(f64::NAN, |k| k[(2, 2)]);
        trace.push(&[
            t,
            0.0,
            force_ref,
            w[2],
            true_f,
            w[0],
            w[1],
            w[2],
            x.translation.x,
            x.translation.y,
            x.translation.z,
            rot[3],
            rot[4],
            rot[5],
            s,
            -z,
            0.0,
            0.0,
            kx,
            UR3_CARTESIAN_STIFFNESS[2],
            if true_f > 0.0 { 1.0 } else { 0.0 },
        ]);
        // Down to the pressing depth, rest, the stroke, rest.
        if z > -depth {
            z = (z - 2e-3 * PERIOD).max(-depth);
        } else if !moving && !ended {
            dwell += 1;
            if dwell > rest {
                moving = true;
                events.push(TaskEvent { time_s: t, kind: TaskEventKind::PathStart });
            }
        } else if moving {
            let (s1, v1, end) = profile.step(s, v, length, PERIOD);
            (s, v) = (s1, v1);
            if end {
                moving = false;
                ended = true;
                dwell = 0;
                events.push(TaskEvent { time_s: t + PERIOD, kind: TaskEventKind::PathEnd });
            }
        } else {
            dwell += 1;
            if dwell > after {
                break;
            }
        }
        let mut target = line.pose(s);
        target.translation.z += z;
        cell.period(&Command::Pose(target));
        tick += 1;
    }
    Ok(TaskResult { trace, events, outcome: Outcome::Completed, period: PERIOD })
}

/// The runs of Table 8: PIV at each of [`PolishProtocol::forces`], then the
/// position-only program, in parallel.
pub fn run_polishing(ur3: &Ur3, p: &PolishProtocol) -> Result<Vec<PolishRun>, Ur3Error> {
    let mut kinds: Vec<Polish> = p.forces.iter().map(|&f| Polish::Controlled(f)).collect();
    kinds.push(Polish::Uncontrolled(p.uncontrolled_force));
    kinds
        .into_par_iter()
        .map(|kind| {
            let result = match kind {
                Polish::Controlled(f) => {
                    run(ur3, Loop::Velocity, Law::Piv.config(Derivative::PerSample), f, &p.surface, &p.stroke, 300)?
                }
                Polish::Uncontrolled(f) => {
                    let nominal = Surface { height: 0.0, slope: 0.0, ..p.surface };
                    position_only(ur3, &p.surface, &p.stroke, pressing_depth(&nominal, f), f, 300)?
                }
            };
            Ok(PolishRun { kind, metrics: result.tracking_metrics(super::PICK_BAND), result })
        })
        .collect()
}
