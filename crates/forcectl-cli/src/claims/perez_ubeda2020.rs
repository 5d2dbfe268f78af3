//! The claims of Pérez-Ubeda et al. 2020 on the simulated UR3: the
//! steady-state forms of Tables 2–4, the inner loops of §6.1 (Fig. 6–8),
//! the outer laws of §6.2 (Fig. 9–10, Tables 6–7) and the polishing task
//! of §6.3 (Fig. 11–12, Table 8). Every verdict is a `judge_*` function of
//! measured values, which `can_fail` also runs on variants.
//!
//! A release build runs the experiments' full protocols (the numbers of
//! `REPRODUCTION.md`); a debug build, which the binary's own tests run, the
//! short ones (`quick()`): the same set-up over shorter strokes.

use std::fmt::Write as _;

use forcectl_sim::metrics::{Criterion, ForceMetrics, TABLE7_PRINTED_WEIGHTS, TABLE7_WEIGHTS, weighted_total};
use forcectl_sim::robot::{UR3_CARTESIAN_DAMPING, ur3};
use forcectl_sim::scenario::task::TaskResult;
use forcectl_sim::scenario::ur3::inner::{InnerProtocol, InnerRun, plate_sensitivity, run_inner, velocity_stall};
use forcectl_sim::scenario::ur3::outer::{Derivative, Law, OuterProtocol, OuterRun, paper_points, run_outer};
use forcectl_sim::scenario::ur3::paper::{TABLE6, TABLE7_POINTS, TABLE7_TOTALS, TABLE8, Table6Row};
use forcectl_sim::scenario::ur3::polishing::{
    Polish, PolishProtocol, PolishRun, position_only, pressing_depth, run_polishing,
};
use forcectl_sim::scenario::ur3::{Loop, Surface, Ur3, Ur3Error};
use plotters::style::RGBColor;

use super::{Claim, Context, Row, Verdict};
use crate::error::CliError;
use crate::plot::{Panel, REFERENCE, Series, time_series_svg};

/// The claims, in the order of the table.
pub(crate) const CLAIMS: [Claim; 5] = [
    Claim {
        id: "pu20.tables2-4",
        title: "steady-state force of the inner loops, printed against derived (Tables 2-4)",
        run: tables,
    },
    Claim { id: "pu20.eq14-loaded-stiffness", title: "the loaded arm's stiffness, eq. 14 against eq. 12", run: loaded },
    Claim { id: "pu20.s6.1-inner-loops", title: "inner loops along the stroke (§6.1, Fig. 6-8)", run: inner },
    Claim { id: "pu20.s6.2-outer-loops", title: "outer laws on the velocity loop (Tables 6-7)", run: outer },
    Claim { id: "pu20.s6.3-polishing", title: "polishing with and without force control (Table 8)", run: polishing },
];

/// Whether the full protocols run (release builds).
const FULL: bool = !cfg!(debug_assertions);

const POLYMER: RGBColor = RGBColor(230, 120, 20);
const ALUMINIUM: RGBColor = RGBColor(30, 90, 200);
const GREEN: RGBColor = RGBColor(40, 150, 60);
const PURPLE: RGBColor = RGBColor(140, 60, 170);
const GREY: RGBColor = RGBColor(120, 120, 120);

fn sim(e: Ur3Error) -> CliError {
    match e {
        Ur3Error::Config(c) => CliError::Config(c),
        other => CliError::Usage(format!("the UR3 experiment: {other}")),
    }
}

fn load() -> Result<Ur3, CliError> {
    Ur3::load().map_err(sim)
}

/// `(t, y)` of a trace column, at most `max` points (every k-th sample).
fn points(r: &TaskResult, column: &str, max: usize) -> Vec<(f64, f64)> {
    let (t, y) = (r.column("time_s"), r.column(column));
    let k = (t.len() / max.max(1)).max(1);
    t.iter().zip(y).step_by(k).map(|(a, b)| (*a, *b)).collect()
}

fn series(name: impl Into<String>, colour: RGBColor, r: &TaskResult, column: &str) -> Series {
    Series { name: name.into(), colour, points: points(r, column, 3000) }
}

fn reference(r: &TaskResult) -> Series {
    series("F_d", REFERENCE, r, "force_ref_n")
}

fn metrics_text(m: &ForceMetrics) -> String {
    format!(
        "mean {:.4} N, std {:.4} N, error {:.2} %, max {:.3} N, min {:.3} N, picks {} below / {} above",
        m.mean, m.std, m.error_pct, m.max, m.min, m.below, m.above
    )
}

// ---------------------------------------------------------------------------
// Tables 2–4.

/// Table 3 eq. 51 (P on the incremental loop by the Jacobian inverse) as
/// printed, `K~_zz K_pf/(1 + K~_zz K_pf) f_d`, against the steady state of
/// the model, `K_pf/(K_pf + (K~^-1)_zz) f_d` (the plane holds z only):
/// printed and derived within 1 % (the forms are exact at rest).
pub(crate) fn judge_printed_form(printed: f64, derived: f64) -> Verdict {
    Verdict::check(
        (printed / derived - 1.0).abs() <= 0.01,
        format!(
            "{:.1}x off: the printed forms hold only where the environment also holds the position-controlled axes",
            printed / derived
        ),
    )
}

/// Printed and derived steady-state force of the P law at `kpf` (m/N) on
/// loop `l` at the stroke's start.
pub(crate) fn printed_and_derived(ur3: &Ur3, l: Loop, kpf: f64, fd: f64) -> Result<(f64, f64, f64, f64), CliError> {
    let q = ur3.joints(0.0, ur3::STROKE_Z).map_err(sim)?;
    let cfg = ur3.loop_config(l, &q);
    let k = cfg.active_matrix(&ur3.arm.chain, &q).ok_or_else(|| CliError::Usage("singular Jacobian".into()))?;
    let c = ur3.compliance_z(l, &q);
    let k_printed = k[(2, 2)];
    Ok((k_printed * kpf / (1.0 + k_printed * kpf) * fd, kpf / (kpf + c) * fd, k_printed, 1.0 / c))
}

fn tables(_ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "pu20.tables2-4";
    let ur3 = load()?;
    let (printed, derived, k_printed, k_derived) = printed_and_derived(&ur3, Loop::Incremental, 1e-4, 5.0)?;
    Ok(vec![Row::new(
        id,
        "Table 3, Jacobian inverse, P on the incremental loop (eq. 51), UR3 at the stroke's start, P at 1e-4 m/N",
        "f = (I + K~ S_f K_pf)^-1 K~ S_f K_pf f_d with K~ = J^-T K_pq J^-1 (Table 3, eq. 51)",
        "printed and derived steady state within 1 % (both exact at rest)",
        format!(
            "K~_zz = {k_printed:.0} N/m, 1/(K~^-1)_zz = {k_derived:.0} N/m (the plane leaves x, y and the rotations \
             free): printed {printed:.2} N, derived {derived:.2} N (simulated: tests/perez_ubeda2020_inner_loops.rs)"
        ),
        judge_printed_form(printed, derived),
    )])
}

// ---------------------------------------------------------------------------
// Eq. 14: the loaded arm's stiffness.

/// How well eq. 12 and eq. 14 predict the compliance of the UR3 (Table 5's
/// joint springs, rigid links) at the stroke's start under a TCP force
/// `load` (N, base frame), against the compliance measured by central
/// differences of its static equilibrium `K_q (q - q0) = J(q)^T f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LoadedStiffness {
    /// Relative error of eq. 12, `J K_q^-1 J^T` (translational block).
    pub(crate) eq12: f64,
    /// Relative error of eq. 14, `J (K_q - K_g)^-1 J^T`.
    pub(crate) eq14: f64,
}

pub(crate) fn measure_loaded(ur3: &Ur3, load: nalgebra::Vector3<f64>) -> Result<LoadedStiffness, CliError> {
    use forcectl_model::pose_error;
    use forcectl_model::stiffness::geometric_stiffness;
    use nalgebra::{Matrix3, Matrix6, Vector6};
    let chain = &ur3.arm.chain;
    let kq = Matrix6::from_diagonal(&ur3.arm.params.stiffness);
    let kq_inv = kq.try_inverse().ok_or_else(|| CliError::Usage("a zero joint stiffness".into()))?;
    let q0 = ur3.joints(0.0, ur3::STROKE_Z).map_err(sim)?;
    let wrench = |f: nalgebra::Vector3<f64>| Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
    let equilibrium = |f: nalgebra::Vector3<f64>| {
        let mut q = q0;
        for _ in 0..200 {
            let next = q0 + kq_inv * chain.jacobian(&q).transpose() * wrench(f);
            let done = (next - q).norm() < 1e-15;
            q = next;
            if done {
                break;
            }
        }
        q
    };
    let q = equilibrium(load);
    let h = 1e-3;
    let mut measured = Matrix3::zeros();
    for i in 0..3 {
        let mut d = nalgebra::Vector3::zeros();
        d[i] = h;
        let dx = pose_error(&chain.fk(&equilibrium(load - d)), &chain.fk(&equilibrium(load + d))) / (2.0 * h);
        measured.set_column(i, &dx.fixed_rows::<3>(0));
    }
    let j = chain.jacobian(&q);
    let kg = geometric_stiffness(chain, &q, &wrench(load));
    let predict = |k: Matrix6<f64>| -> Result<Matrix3<f64>, CliError> {
        let c = j * k.try_inverse().ok_or_else(|| CliError::Usage("singular joint stiffness".into()))? * j.transpose();
        Ok(c.fixed_view::<3, 3>(0, 0).into_owned())
    };
    let err = |c: Matrix3<f64>| (c - measured).norm() / measured.norm();
    Ok(LoadedStiffness { eq12: err(predict(kq)?), eq14: err(predict(kq - kg)?) })
}

/// Eq. 14 is "an improved version of the cartesian stiffness matrix":
/// under load it predicts the compliance at least ten times better than
/// eq. 12, and within 0.1 % (it is exact to first order).
pub(crate) fn judge_loaded(m: &LoadedStiffness) -> Verdict {
    Verdict::check(m.eq14 < 0.1 * m.eq12 && m.eq14 < 1e-3, "eq. 14 is no better than eq. 12 here")
}

fn loaded(_ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "pu20.eq14-loaded-stiffness";
    let ur3 = load()?;
    let load = nalgebra::Vector3::new(0.0, 3.0, 10.0);
    let m = measure_loaded(&ur3, load)?;
    Ok(vec![Row::new(
        id,
        "UR3 at the stroke's start, Table 5's joint springs, rigid links, a 10 N push and 3 N of friction at the \
         TCP (OUR load): compliance from the static equilibrium against eq. 12 and eq. 14",
        "\"the conservative congruence transformation - Equation (14) - giving an improved version of the \
         cartesian stiffness matrix\", K_x = J^-T (K_q - K_g) J^-1 (§4.1)",
        "eq. 14's error at least 10x below eq. 12's and under 0.1 %",
        format!("relative error of the translational compliance: eq. 12 {:.2e}, eq. 14 {:.2e}", m.eq12, m.eq14),
        judge_loaded(&m),
    )])
}

// ---------------------------------------------------------------------------
// §6.1.

fn inner_trace_name(r: &InnerRun) -> String {
    format!("traces/s6.1_{}_{}.csv", r.l.tag(), r.plate)
}

fn segments_text(r: &InnerRun) -> String {
    let s: Vec<String> = r.segments.iter().map(|s| format!("{:.2}", s.mean)).collect();
    s.join(" ")
}

fn inner(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "pu20.s6.1-inner-loops";
    let ur3 = load()?;
    let p = if FULL { InnerProtocol::full() } else { InnerProtocol::quick() };
    let runs = run_inner(&ur3, &p).map_err(sim)?;
    for r in &runs {
        ctx.trace(&inner_trace_name(r), &r.result.trace)?;
    }
    let get = |l: Loop, plate: &str| runs.iter().find(|r| r.l == l && r.plate == plate);
    let (Some(vp), Some(va), Some(ip), Some(ia), Some(ap), Some(aa)) = (
        get(Loop::Velocity, "polymer"),
        get(Loop::Velocity, "aluminium"),
        get(Loop::Incremental, "polymer"),
        get(Loop::Incremental, "aluminium"),
        get(Loop::Absolute, "polymer"),
        get(Loop::Absolute, "aluminium"),
    ) else {
        return Err(CliError::Usage("§6.1: a run is missing".into()));
    };
    let stroke = format!("y = {:.2} -> {:.2} m at {} mm/s", p.stroke.from, p.stroke.to, p.stroke.speed * 1e3);

    // Figures 6-8.
    let force_panel = |runs: &[(&InnerRun, &str, RGBColor)]| Panel {
        y_label: "F_z (N)".into(),
        series: std::iter::once(reference(&runs[0].0.result))
            .chain(runs.iter().map(|(r, name, c)| series(*name, *c, &r.result, "force_n")))
            .collect(),
        marks: runs[0].0.result.stroke().map(|(a, b)| vec![a, b]).unwrap_or_default(),
        y_range: Some((0.0, 10.0)),
    };
    ctx.write(
        "figures/fig6_position_loop.svg",
        time_series_svg(
            &format!("Fig. 6: incremental position loop (J^-1), P + FF, {stroke}"),
            &[force_panel(&[(ip, "polymer", POLYMER), (ia, "aluminium", ALUMINIUM)])],
        )?
        .as_bytes(),
    )?;
    let kz = Panel {
        y_label: "stiffness (kN/m, N/m x 100)".into(),
        series: vec![
            Series {
                name: "K_z, eq. 12 (kN/m)".into(),
                colour: GREY,
                points: points(&ip.result, "kz_n_per_m", 3000).into_iter().map(|(t, k)| (t, k * 1e-3)).collect(),
            },
            Series {
                name: "loop's 1/C_zz (N/m / 100)".into(),
                colour: POLYMER,
                points: points(&ip.result, "active_k_n", 3000).into_iter().map(|(t, k)| (t, k * 0.5)).collect(),
            },
        ],
        marks: ip.result.stroke().map(|(a, b)| vec![a, b]).unwrap_or_default(),
        y_range: None,
    };
    ctx.write(
        "figures/fig7_stiffness.svg",
        time_series_svg(
            "Fig. 7: force and stiffness along the stroke, incremental position loop (J^-1), polymer",
            &[force_panel(&[(ip, "F_z, polymer", POLYMER)]), kz],
        )?
        .as_bytes(),
    )?;
    ctx.write(
        "figures/fig8_velocity_loop.svg",
        time_series_svg(
            &format!("Fig. 8: velocity loop (J^T, eq. 25), P, {stroke}"),
            &[force_panel(&[(vp, "polymer", POLYMER), (va, "aluminium", ALUMINIUM)])],
        )?
        .as_bytes(),
    )?;
    ctx.write(
        "figures/s6.1_absolute_loop.svg",
        time_series_svg(
            &format!("§6.1: absolute position loop (J^-1), P + FF, {stroke}"),
            &[force_panel(&[(ap, "polymer", POLYMER), (aa, "aluminium", ALUMINIUM)])],
        )?
        .as_bytes(),
    )?;

    let mut rows = Vec::new();
    let f_ref = p.force_ref;
    rows.push(Row::new(
        id,
        format!("velocity loop (eq. 25's integral, J^T), P law, {stroke}"),
        "\"the force is maintained around the reference value throughout the trajectory ... no significant \
         difference in the force error between materials\" (§6.1.3, Fig. 8)",
        "every sixth of the stroke within 1 % of 5 N on both plates (1 %: ours)",
        format!(
            "segment means, polymer: {}; aluminium: {} N ({} contact losses at the impact)",
            segments_text(vp),
            segments_text(va),
            va.result.contact_losses()
        ),
        judge_uniform(vp, va, f_ref),
    ));
    let (k0, k1) = (ip.segments.first().map_or(f64::NAN, |s| s.kz), ip.segments.last().map_or(f64::NAN, |s| s.kz));
    rows.push(Row::new(
        id,
        "incremental position loop (J^-1), P + constant FF (eq. 53 at the start; OUR tuning), polymer",
        "\"The force error at the end of the stroke (from 150 s) is mainly due to the changes produced in the \
         cartesian stiffness\" (§6.1.2, Fig. 6-7)",
        "the force falls by more than 8 % from the first to the last sixth while K_z falls (8 %: ours)",
        format!(
            "segment means {} N ({:+.1} %) while K_z falls {:.0} -> {:.0} kN/m",
            segments_text(ip),
            100.0 * ip.drift().unwrap_or(f64::NAN),
            k0 * 1e-3,
            k1 * 1e-3,
        ),
        judge_drift(ip),
    ));
    rows.push(Row::new(
        id,
        "incremental position loop (J^-1) on aluminium",
        "\"the force shows higher deviations in the aluminium as a result of seizing between same materials\" \
         (§6.1.2, Fig. 6: no bouncing shown)",
        "the stroke completes without contact loss after the impact, std on aluminium above that on polymer",
        inner_text(ia),
        judge_aluminium(ia, ip),
    ));
    let heights = [-0.5e-3, 0.0, 0.5e-3];
    let abs = plate_sensitivity(&ur3, &p, Loop::Absolute, &heights).map_err(sim)?;
    let inc = plate_sensitivity(&ur3, &p, Loop::Incremental, &heights).map_err(sim)?;
    let q0 = ur3.joints(p.stroke.from, ur3::STROKE_Z).map_err(sim)?;
    let c = ur3.compliance_z(Loop::Absolute, &q0);
    let k_e = forcectl_sim::env::geometry::Material::POLYMER.stiffness;
    let predicted = 0.5e-3 / (c + p.kp_position + 1.0 / k_e);
    let slope = |v: &[(f64, f64)]| 0.5 * (v[2].1 - v[0].1);
    let (sa, si) = (slope(&abs), slope(&inc));
    rows.push(Row::new(
        id,
        "absolute position loop (J^-1), P + eq. 45's FF for the programmed surface: the plate moved by 0.5 mm",
        "\"the performance of the absolute position loop depends on the characteristics of the environment much \
         more than the others\" (§6.1.1; Table 2: x_e enters, Table 3: not)",
        "its force moves by 0.5 mm/(C_zz + K_pf + 1/k_e) within 25 %, the incremental loop's by under a fifth of that",
        format!("{sa:+.3} N per +0.5 mm (closed form {predicted:.3} N); the incremental loop's {si:+.3} N"),
        judge_sensitivity(sa, si, predicted),
    ));
    rows.push(Row::new(
        id,
        "absolute position loop (J^-1) on aluminium, against the other two",
        "\"bouncing ... hard impacts against the piece, and the security measures were activated, causing an \
         emergency stop ... It was the worst of three\" (§6.1.1)",
        "it stops earlier than either other loop (or, if none stops, loses contact more often)",
        format!("absolute: {}; incremental: {}; velocity: {}", fate(aa), fate(ia), fate(va)),
        judge_worst(aa, &[ia, va]),
    ));
    let (r, approach, reapproach) = velocity_stall(&ur3, &p, 8.0, Loop::VelocityP).map_err(sim)?;
    ctx.trace("traces/s6.1_velocity_p_polymer.csv", &r.trace)?;
    let stall = Stall::of(&r, approach, reapproach);
    rows.push(Row::new(
        id,
        "P velocity loop without integral (eq. 55, J^T, OUR K_px-dot = 40 N s/m), approach at 2 mm/s",
        "\"we can calculate the force as the product of the proportional gain matrix and the desired velocity\", \
         f = K_px-dot x-dot_d (§4.4.1, eq. 56)",
        "resting force within 20 % of K_px-dot v at the speed it rests at; the stroke never starts",
        format!(
            "after {} contact losses it rests with {:.3} N (K_px-dot v = {:.3} N); {}",
            r.contact_losses(),
            stall.resting,
            stall.expected,
            if r.stroke().is_some() { "the stroke started" } else { "never 1 N: the approach cannot finish" }
        ),
        stall.verdict(),
    ));
    Ok(rows)
}

/// Eq. 56 on a run of the approach: what it rests with and what the
/// equation expects.
pub(crate) struct Stall {
    /// The true force at the end, N.
    pub(crate) resting: f64,
    /// `K_px-dot v`, N.
    pub(crate) expected: f64,
    /// Whether the stroke started.
    pub(crate) stroke: bool,
}

impl Stall {
    pub(crate) fn of(r: &TaskResult, approach: f64, reapproach: f64) -> Self {
        let v = if r.contact_losses() == 0 { approach } else { reapproach };
        Self {
            resting: r.column("true_force_n").last().copied().unwrap_or(f64::NAN),
            expected: UR3_CARTESIAN_DAMPING[2] * v,
            stroke: r.stroke().is_some(),
        }
    }

    pub(crate) fn verdict(&self) -> Verdict {
        Verdict::check(
            !self.stroke && (self.resting - self.expected).abs() < 0.2 * self.expected,
            "the stroke started, or the resting force is not K_px-dot v",
        )
    }
}

fn inner_text(r: &InnerRun) -> String {
    if r.completed() {
        format!(
            "{} contact losses, segment means {} N, std {:.3} N",
            r.result.contact_losses(),
            segments_text(r),
            r.metrics.map_or(f64::NAN, |m| m.std)
        )
    } else {
        fate(r)
    }
}

fn fate(r: &InnerRun) -> String {
    match r.result.emergency_stop() {
        Some(t) => format!("{} contact losses, emergency stop at {t:.1} s", r.result.contact_losses()),
        None => format!("{} contact losses, completed", r.result.contact_losses()),
    }
}

/// §6.1.3 on the runs `a`, `b` (two plates).
pub(crate) fn judge_uniform(a: &InnerRun, b: &InnerRun, f_ref: f64) -> Verdict {
    let ok = |r: &InnerRun| r.completed() && r.worst_segment_error(f_ref).is_some_and(|e| e < 0.01);
    Verdict::check(ok(a) && ok(b), "a segment more than 1 % off 5 N, or a run stopped")
}

/// §6.1.2: the force drifts with the stiffness along the stroke.
pub(crate) fn judge_drift(r: &InnerRun) -> Verdict {
    let falls = match (r.segments.first(), r.segments.last()) {
        (Some(a), Some(b)) => b.kz < a.kz,
        _ => false,
    };
    Verdict::check(r.completed() && falls && r.drift().is_some_and(|d| d < -0.08), "no drift of 8 % along the stroke")
}

/// §6.1.2 on aluminium: higher deviations than on polymer, no bouncing.
pub(crate) fn judge_aluminium(alu: &InnerRun, poly: &InnerRun) -> Verdict {
    let std = |r: &InnerRun| r.metrics.map_or(f64::NAN, |m| m.std);
    Verdict::check(
        alu.completed() && alu.result.contact_losses() <= 1 && std(alu) > std(poly),
        "the simulated aluminium contact is nearly undamped (zeta ~ 0.02): the J^-1 position loops bounce at the impact",
    )
}

/// §6.1.1: the absolute loop depends on the plate, the incremental not.
pub(crate) fn judge_sensitivity(absolute: f64, incremental: f64, predicted: f64) -> Verdict {
    Verdict::check(
        (absolute - predicted).abs() < 0.25 * predicted && incremental.abs() < 0.2 * predicted,
        "the absolute loop's force does not follow the plate, or the incremental one's does",
    )
}

/// §6.1.1: the absolute loop the worst of three on aluminium.
pub(crate) fn judge_worst(absolute: &InnerRun, others: &[&InnerRun]) -> Verdict {
    let stop = |r: &InnerRun| r.result.emergency_stop().unwrap_or(f64::INFINITY);
    let worst = match absolute.result.emergency_stop() {
        Some(t) => others.iter().all(|o| t < stop(o)),
        None => {
            others.iter().all(|o| o.result.emergency_stop().is_none())
                && others.iter().all(|o| absolute.result.contact_losses() > o.result.contact_losses())
        }
    };
    Verdict::check(worst, "another loop stops earlier, or loses contact as often")
}

// ---------------------------------------------------------------------------
// §6.2 and Table 7.

fn paper_text(r: &Table6Row) -> String {
    format!(
        "mean {:.4} N, std {:.4} N, error {:.2} %, max {:.3} N, min {:.3} N, picks {} below / {} above",
        r.mean, r.std, r.error_pct, r.max, r.min, r.below, r.above
    )
}

fn ranking(names: &[&str], totals: &[f64]) -> String {
    let mut order: Vec<usize> = (0..names.len()).collect();
    order.sort_by(|a, b| totals[*b].total_cmp(&totals[*a]));
    order.iter().map(|&i| format!("{} {:.2}", names[i], totals[i])).collect::<Vec<_>>().join(" > ")
}

fn table6_csv(runs: &[OuterRun]) -> String {
    let mut s = String::from("law,source,mean_n,std_n,error_pct,max_n,min_n,picks_below,picks_above,duration_s\n");
    for l in Law::ALL {
        let p = l.row();
        let _ = writeln!(
            s,
            "{},paper,{},{},{},{},{},{},{},",
            p.law, p.mean, p.std, p.error_pct, p.max, p.min, p.below, p.above
        );
        if let Some(m) =
            runs.iter().find(|r| r.law == l && r.derivative == Derivative::PerSample).and_then(|r| r.metrics)
        {
            let _ = writeln!(
                s,
                "{},ours,{},{},{},{},{},{},{},{}",
                p.law, m.mean, m.std, m.error_pct, m.max, m.min, m.below, m.above, m.duration_s
            );
        }
    }
    s
}

fn table7_csv(ours: &[(Law, [u8; 7])]) -> String {
    let mut s = String::from("law,source");
    for c in Criterion::ALL {
        let _ = write!(s, ",{}", c.name());
    }
    s.push_str(",total\n");
    let theirs = paper_points();
    for (i, l) in Law::ALL.iter().enumerate() {
        for (source, pts) in [("paper", TABLE7_POINTS[i]), ("our rule on the paper's Table 6", theirs[i])] {
            let _ = write!(s, "{},{source}", l.name());
            for p in pts {
                let _ = write!(s, ",{p}");
            }
            let _ = writeln!(s, ",{:.4}", weighted_total(&pts, &TABLE7_WEIGHTS));
        }
        if let Some((_, pts)) = ours.iter().find(|(x, _)| x == l) {
            let _ = write!(s, "{},our rule on our runs", l.name());
            for p in pts {
                let _ = write!(s, ",{p}");
            }
            let _ = writeln!(s, ",{:.4}", weighted_total(pts, &TABLE7_WEIGHTS));
        }
    }
    s
}

fn outer(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "pu20.s6.2-outer-loops";
    let ur3 = load()?;
    let p = if FULL { OuterProtocol::full() } else { OuterProtocol::quick() };
    let runs = run_outer(&ur3, &p).map_err(sim)?;
    let get = |l: Law, d: Derivative| runs.iter().find(|r| r.law == l && r.derivative == d);
    for r in &runs {
        let tag = match r.derivative {
            Derivative::AsPrinted if r.law == Law::Pd => "pd_as_printed",
            _ => r.law.tag(),
        };
        ctx.trace(&format!("traces/s6.2_{tag}.csv"), &r.result.trace)?;
    }
    let stroke = format!("polymer, y = {:.2} -> {:.2} m at {} mm/s", p.stroke.from, p.stroke.to, p.stroke.speed * 1e3);
    let panel = |laws: &[(Law, RGBColor)]| -> Panel {
        let mut s = Vec::new();
        if let Some(r) = get(laws[0].0, Derivative::PerSample) {
            s.push(reference(&r.result));
        }
        for &(l, c) in laws {
            if let Some(r) = get(l, Derivative::PerSample) {
                s.push(series(l.name(), c, &r.result, "force_n"));
            }
        }
        Panel { y_label: "F_z (N)".into(), series: s, marks: vec![], y_range: Some((0.0, 12.0)) }
    };
    ctx.write(
        "figures/fig9_p_pv_pd.svg",
        time_series_svg(
            &format!("Fig. 9: P, PV, PD on the velocity loop, {stroke}"),
            &[panel(&[(Law::P, POLYMER), (Law::Pv, GREEN), (Law::Pd, ALUMINIUM)])],
        )?
        .as_bytes(),
    )?;
    ctx.write(
        "figures/fig10_pi_ff.svg",
        time_series_svg(
            &format!("Fig. 10: P, PI, P+FF on the velocity loop, {stroke}"),
            &[panel(&[(Law::P, POLYMER), (Law::Pi, PURPLE), (Law::PFf, GREEN)])],
        )?
        .as_bytes(),
    )?;
    ctx.write("tables/table6.csv", table6_csv(&runs).as_bytes())?;

    let mut rows = Vec::new();
    let m = |l: Law, d: Derivative| get(l, d).and_then(|r| r.metrics);
    let per = |l: Law| m(l, Derivative::PerSample);
    // The error of every law.
    let small = "\"It may be appreciated that the error is very small for all the outer loops\" (§6.2.3, Table 6: \
                 0.02-0.29 %)";
    let small_criterion = "error <= 0.3 % (the largest printed, PD's 0.29 %, rounded up)";
    for (l, d) in Law::ALL.iter().map(|&l| (l, Derivative::PerSample)).chain([(Law::Pd, Derivative::AsPrinted)]) {
        let Some(r) = get(l, d) else { continue };
        let name = match (l, d) {
            (Law::Pd, Derivative::PerSample) => "PD, K_df READ BY US as the gain on the per-sample difference".into(),
            (Law::Pd, Derivative::AsPrinted) => "PD, K_df = 0.03 on de/dt as printed".into(),
            _ => l.name().to_string(),
        };
        rows.push(Row::new(
            id,
            format!("Table 6, {name}; {stroke}"),
            format!("{small}; {}: {}", l.name(), paper_text(l.row())),
            small_criterion,
            r.metrics.map_or("the stroke never started".into(), |m| {
                format!("{}; {} contact losses", metrics_text(&m), r.result.contact_losses())
            }),
            judge_small_error(r.metrics),
        ));
    }
    let (p, pv, pd, pi, piv, pff) =
        (per(Law::P), per(Law::Pv), per(Law::Pd), per(Law::Pi), per(Law::Piv), per(Law::PFf));
    let pct_change = |a: usize, b: usize| 100.0 * (a as f64 / b as f64 - 1.0);
    rows.push(Row::new(
        id,
        "PV against P (K_vf = 0.03)",
        "\"PV shows a slight improvement in damping peak force by 30%\" (§6.2.1); Table 6: picks < 4 N 231 vs 324 \
         (-29 %), max 6.88 vs 6.97 N (-5 %)",
        "PV's picks below 4 N 20-40 % fewer than P's (the only Table 6 figure near 30 %; the maxima, -5 %, would \
         fail the paper itself)",
        match (p, pv) {
            (Some(p), Some(v)) => format!(
                "picks < 4 N {} vs {} ({:+.0} %); max {:.3} vs {:.3} N",
                v.below,
                p.below,
                pct_change(v.below, p.below),
                v.max,
                p.max
            ),
            _ => "a stroke never started".into(),
        },
        judge_pv(pv, p),
    ));
    rows.push(Row::new(
        id,
        "PD against P and PV (OUR per-sample reading of K_df)",
        "\"generating peaks up to 34% higher ... than the pure proportional controller\" (§6.2.1); \"the derivative \
         action in the force is worse than the feedback velocity action\" (§6.2.3)",
        "PD's std and highest force above both P's and PV's",
        match (pd, p, pv) {
            (Some(d), Some(p), Some(v)) => format!(
                "std {:.3} vs {:.3} / {:.3} N; max {:.2} vs {:.2} / {:.2} N ({:+.0} % over P)",
                d.std,
                p.std,
                v.std,
                d.max,
                p.max,
                v.max,
                100.0 * (d.max / p.max - 1.0)
            ),
            _ => "a stroke never started".into(),
        },
        judge_pd(pd, p, pv),
    ));
    let ff_shift = 100.0 * TABLE6[5].ff / TABLE6[5].kpf;
    rows.push(Row::new(
        id,
        "P+FF against P (constant FF = 1e-6)",
        "\"even using a constant feedforward ... P + FF allows to reduce the error from 0.11% to 0.02%\" (§6.2.2; \
         Table 6: P 0.13 %, P+FF 0.02 %)",
        "P+FF's error below half of P's",
        match (p, pff) {
            (Some(p), Some(f)) => format!(
                "P {:.3} %, P+FF {:.3} % (mean {:+.3} % against P's; on an integrating loop a constant FF shifts \
                 the force by FF/K_pf = {ff_shift:+.2} %)",
                p.error_pct,
                f.error_pct,
                100.0 * (f.mean - p.mean) / 5.0
            ),
            _ => "a stroke never started".into(),
        },
        judge_ff(pff, p),
    ));
    let late = |l: Law| get(l, Derivative::PerSample).and_then(|r| late_error_pct(&r.result, 5.0));
    rows.push(Row::new(
        id,
        "PI and PIV against P (K_if = 0.0001)",
        "Table 6: error PI 0.10 %, PIV 0.11 %, P 0.13 %; \"the integrator does not eliminate the error\" (§3)",
        "PI's and PIV's error at most P's",
        match (p, pi, piv) {
            (Some(p), Some(i), Some(v)) => format!(
                "P {:.3} %, PI {:.3} %, PIV {:.3} %; over the stroke's second half P {:.3} %, PI {:.3} %, PIV {:.3} %",
                p.error_pct,
                i.error_pct,
                v.error_pct,
                late(Law::P).unwrap_or(f64::NAN),
                late(Law::Pi).unwrap_or(f64::NAN),
                late(Law::Piv).unwrap_or(f64::NAN)
            ),
            _ => "a stroke never started".into(),
        },
        judge_integral(pi, piv, p),
    ));
    rows.push(Row::new(
        id,
        "PI and PIV against P+FF: spread and picks",
        "\"PI and PIV have better standard deviation and fewer peaks outside the range of +-1 N\" (§6.2.3; Table 6: \
         std 0.448, 0.434 vs 0.453 N)",
        "PI's and PIV's std and picks (< 4 N plus > 6 N) below P+FF's",
        match (pi, piv, pff) {
            (Some(i), Some(v), Some(f)) => format!(
                "std PI {:.4}, PIV {:.4}, P+FF {:.4} N; picks {}, {}, {}",
                i.std,
                v.std,
                f.std,
                i.below + i.above,
                v.below + v.above,
                f.below + f.above
            ),
            _ => "a stroke never started".into(),
        },
        judge_spread(pi, piv, pff),
    ));

    // Table 7.
    let mut ours: Vec<(Law, [u8; 7])> = Vec::new();
    for l in Law::ALL {
        if let Some(pts) = get(l, Derivative::PerSample).and_then(OuterRun::points) {
            ours.push((l, pts));
        }
    }
    ctx.write("tables/table7.csv", table7_csv(&ours).as_bytes())?;
    let names: Vec<&str> = Law::ALL.iter().map(|l| l.name()).collect();
    let printed: Vec<f64> = TABLE7_POINTS.iter().map(|p| weighted_total(p, &TABLE7_PRINTED_WEIGHTS)).collect();
    rows.push(Row::new(
        id,
        "Table 7 totals from its printed points and printed weights",
        "weights 46/19/11/11/4/4/6 %; totals PV 3.60, PD 3.46, PI 4.33, PIV 4.40, P+FF 4.37 (Table 7)",
        "every printed total within 0.005 of sum(points x weights)",
        format!(
            "{} (P, not printed: {:.2}); the weights sum to 101 %",
            (1..6).map(|i| format!("{} {:.4}", names[i], printed[i])).collect::<Vec<_>>().join(", "),
            printed[0]
        ),
        judge_totals(&printed),
    ));
    let violations = monotone_violations();
    rows.push(Row::new(
        id,
        "Table 7 points against Table 6's values",
        "\"The options were evaluated with a score from 1 to 5, with 5 being the best score\" (§6.2.3)",
        "in every column, a better Table 6 value never scores fewer points",
        if violations.is_empty() { "consistent".into() } else { violations.join("; ") },
        Verdict::check(violations.is_empty(), "the points are not a monotone function of Table 6"),
    ));
    let our_totals: Vec<f64> = Law::ALL
        .iter()
        .map(|l| ours.iter().find(|(x, _)| x == l).map_or(f64::NAN, |(_, p)| weighted_total(p, &TABLE7_WEIGHTS)))
        .collect();
    rows.push(Row::new(
        id,
        "Table 7 on our runs, scored by OUR rule (metrics::ScoringRule::DOCUMENTED; the paper states none)",
        "\"The total scores indicate that the use of a PIV algorithm is the most suitable option\" (§6.2.3)",
        "PIV has the highest total",
        ranking(&names, &our_totals),
        judge_best(&names, &our_totals, "PIV"),
    ));
    Ok(rows)
}

/// Mean error over the second half of the stroke, %.
pub(crate) fn late_error_pct(r: &TaskResult, f_ref: f64) -> Option<f64> {
    let (a, b) = r.stroke()?;
    let mid = 0.5 * (a + b);
    let (t, f) = (r.column("time_s"), r.column("force_n"));
    let v: Vec<f64> = t.iter().zip(f).filter(|(t, _)| **t >= mid && **t <= b).map(|(_, f)| *f).collect();
    (!v.is_empty()).then(|| 100.0 * (v.iter().sum::<f64>() / v.len() as f64 - f_ref).abs() / f_ref)
}

pub(crate) fn judge_small_error(m: Option<ForceMetrics>) -> Verdict {
    match m {
        Some(m) => Verdict::check(m.error_pct <= 0.3, format!("error {:.2} %", m.error_pct)),
        None => Verdict::not_measured("the stroke never started"),
    }
}

pub(crate) fn judge_pv(pv: Option<ForceMetrics>, p: Option<ForceMetrics>) -> Verdict {
    match (pv, p) {
        (Some(v), Some(p)) if p.below > 0 => {
            let r = 1.0 - v.below as f64 / p.below as f64;
            Verdict::check((0.2..=0.4).contains(&r), format!("{:.0} % fewer picks below 4 N", 100.0 * r))
        }
        _ => Verdict::not_measured("no picks below 4 N for P, or a stroke never started"),
    }
}

pub(crate) fn judge_pd(pd: Option<ForceMetrics>, p: Option<ForceMetrics>, pv: Option<ForceMetrics>) -> Verdict {
    match (pd, p, pv) {
        (Some(d), Some(p), Some(v)) => Verdict::check(
            d.std > p.std && d.std > v.std && d.max > p.max && d.max > v.max,
            "PD is not worse than P and PV",
        ),
        _ => Verdict::not_measured("a stroke never started"),
    }
}

pub(crate) fn judge_ff(pff: Option<ForceMetrics>, p: Option<ForceMetrics>) -> Verdict {
    match (pff, p) {
        (Some(f), Some(p)) => Verdict::check(
            f.error_pct < 0.5 * p.error_pct,
            "on an integrating velocity loop a constant FF biases the force by FF f_d/K_pf (+0.1 %) and cannot \
             cancel an error",
        ),
        _ => Verdict::not_measured("a stroke never started"),
    }
}

pub(crate) fn judge_integral(pi: Option<ForceMetrics>, piv: Option<ForceMetrics>, p: Option<ForceMetrics>) -> Verdict {
    match (pi, piv, p) {
        (Some(i), Some(v), Some(p)) => Verdict::check(
            i.error_pct <= p.error_pct && v.error_pct <= p.error_pct,
            "the integrator (zero at 0.1 rad/s) on a loop that already integrates adds a slow mode: the error is \
             the stroke's start not yet recovered (compare the second half)",
        ),
        _ => Verdict::not_measured("a stroke never started"),
    }
}

pub(crate) fn judge_spread(pi: Option<ForceMetrics>, piv: Option<ForceMetrics>, pff: Option<ForceMetrics>) -> Verdict {
    match (pi, piv, pff) {
        (Some(i), Some(v), Some(f)) => {
            let picks = |m: &ForceMetrics| m.below + m.above;
            Verdict::check(
                i.std < f.std && v.std < f.std && picks(&i) < picks(&f) && picks(&v) < picks(&f),
                "the spread is the friction-driven vibration of the sliding probe, the same for every law",
            )
        }
        _ => Verdict::not_measured("a stroke never started"),
    }
}

/// Table 7's printed totals against `totals` (in Table 6's order).
pub(crate) fn judge_totals(totals: &[f64]) -> Verdict {
    let off: Vec<String> = TABLE7_TOTALS
        .iter()
        .zip(totals)
        .zip(Law::ALL)
        .filter_map(|((t, x), l)| {
            t.filter(|t| (t - x).abs() > 0.005).map(|t| format!("{} {x:.2} for {t:.2}", l.name()))
        })
        .collect();
    Verdict::check(off.is_empty(), off.join(", "))
}

/// Whether `best` has the highest of `totals`.
pub(crate) fn judge_best(names: &[&str], totals: &[f64], best: &str) -> Verdict {
    let first = (0..names.len()).max_by(|a, b| totals[*a].total_cmp(&totals[*b])).map_or("-", |i| names[i]);
    Verdict::check(first == best, format!("{first} first"))
}

/// Pairs of laws whose Table 7 points contradict their Table 6 values.
fn monotone_violations() -> Vec<String> {
    // Columns 1-5 of Table 7 (std, picks > 6, picks < 4, max, min), each
    // as a badness to compare.
    type Badness = fn(&Table6Row) -> f64;
    let badness: [(usize, &str, Badness); 5] = [
        (1, "std", |r| r.std),
        (2, "picks > 6 N", |r| r.above as f64),
        (3, "picks < 4 N", |r| r.below as f64),
        (4, "max", |r| r.max),
        (5, "min", |r| -r.min),
    ];
    let mut out = Vec::new();
    for (col, name, bad) in badness {
        for i in 0..6 {
            for j in 0..6 {
                if bad(&TABLE6[i]) < bad(&TABLE6[j]) && TABLE7_POINTS[i][col] < TABLE7_POINTS[j][col] {
                    out.push(format!(
                        "{name}: {} gets {} for a better value than {}'s {}",
                        TABLE6[i].law, TABLE7_POINTS[i][col], TABLE6[j].law, TABLE7_POINTS[j][col]
                    ));
                }
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------
// §6.3.

fn polishing(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "pu20.s6.3-polishing";
    let ur3 = load()?;
    let p = if FULL { PolishProtocol::full() } else { PolishProtocol::quick() };
    let runs = run_polishing(&ur3, &p).map_err(sim)?;
    let find = |k: fn(&Polish) -> bool| runs.iter().find(|r| k(&r.kind));
    let (Some(c5), Some(c10), Some(wo)) = (
        find(|k| matches!(k, Polish::Controlled(f) if *f == 5.0)),
        find(|k| matches!(k, Polish::Controlled(f) if *f == 10.0)),
        find(|k| matches!(k, Polish::Uncontrolled(_))),
    ) else {
        return Err(CliError::Usage("§6.3: a run is missing".into()));
    };
    for (r, tag) in [(c5, "piv_5n"), (c10, "piv_10n"), (wo, "position_only")] {
        ctx.trace(&format!("traces/s6.3_{tag}.csv"), &r.result.trace)?;
    }
    let figure = |r: &PolishRun, extra: Option<&PolishRun>| -> Panel {
        let mut s = vec![reference(&r.result), series("F_z", ALUMINIUM, &r.result, "fz_n")];
        s.push(series("F_y", GREEN, &r.result, "fy_n"));
        s.push(series("F_x", PURPLE, &r.result, "fx_n"));
        if let Some(w) = extra {
            s.push(series("F_z without force control", POLYMER, &w.result, "fz_n"));
        }
        Panel { y_label: "force (N)".into(), series: s, marks: vec![], y_range: None }
    };
    let plate = "pad on aluminium, plate 1 mm low and falling 1 mm over the stroke";
    let setup = format!(
        "y = {:.1} -> {:.1} m at {} mm/s, {plate} (the plate error: OURS)",
        p.stroke.from,
        p.stroke.to,
        p.stroke.speed * 1e3
    );
    ctx.write(
        "figures/fig11_polishing_5n.svg",
        time_series_svg(&format!("Fig. 11: polishing, PIV, 5 N, {plate}"), &[figure(c5, Some(wo))])?.as_bytes(),
    )?;
    ctx.write(
        "figures/fig12_polishing_10n.svg",
        time_series_svg(&format!("Fig. 12: polishing, PIV, 10 N, {plate}"), &[figure(c10, None)])?.as_bytes(),
    )?;
    let mut rows = Vec::new();
    let wm = wo.metrics;
    for (r, paper) in [(c5, &TABLE8[0]), (c10, &TABLE8[1])] {
        let Polish::Controlled(f) = r.kind else { continue };
        rows.push(Row::new(
            id,
            format!("Table 8, PIV at {f} N; {setup}"),
            format!("\"the force F_z remains stable\" (§6.3); Table 8: {}", table8_text(paper)),
            "error <= 1 % (the larger printed, 0.95 %, rounded up), std below the run without force control",
            r.metrics.map_or("no stroke".into(), |m| metrics_text(&m)),
            judge_controlled(r.metrics, wm),
        ));
    }
    let nominal = Surface { height: 0.0, slope: 0.0, ..p.surface };
    let on_nominal = position_only(&ur3, &nominal, &p.stroke, pressing_depth(&nominal, 5.0), 5.0, 300)
        .map_err(sim)?
        .tracking_metrics(forcectl_sim::scenario::ur3::PICK_BAND);
    for (m, plate) in [(wm, setup.as_str()), (on_nominal, "the nominal plate where the program was set (no error)")] {
        rows.push(Row::new(
            id,
            format!("Table 8, without force control (path set for 5 N on the nominal plate); {plate}"),
            format!(
                "\"without external force control is not possible to maintain the reference force\" (§6.3); \
                 Table 8: {}",
                table8_text(&TABLE8[2])
            ),
            "error above 20 %",
            m.map_or("no stroke".into(), |m| metrics_text(&m)),
            judge_uncontrolled(m),
        ));
    }
    let mean_abs = |r: &PolishRun, c: &str| mean_abs_on_stroke(&r.result, c);
    let fy = (mean_abs(c5, "fy_n"), mean_abs(c10, "fy_n"));
    rows.push(Row::new(
        id,
        "F_y against F_z (PIV, 5 and 10 N)",
        "\"The force F_y was produced by the friction along the trajectory ... the force F_x and F_y increase if \
         the force F_z increases\" (§6.3, Fig. 11-12)",
        "mean |F_y| over the stroke at 10 N at least 1.5 times that at 5 N",
        format!(
            "|F_y| {:.2} -> {:.2} N (mu F_z with mu = {}); F_x, which the paper puts down to the pad's rotation \
             (not simulated: not judged), {:.3} -> {:.3} N",
            fy.0,
            fy.1,
            p.surface.material.friction,
            mean_abs(c5, "fx_n"),
            mean_abs(c10, "fx_n")
        ),
        judge_grows(fy),
    ));
    Ok(rows)
}

fn table8_text(r: &forcectl_sim::scenario::ur3::paper::Table8Row) -> String {
    format!("mean {:.4} N, std {:.4} N, error {:.2} %", r.mean, r.std, r.error_pct)
}

/// Mean of `|column|` over the stroke.
pub(crate) fn mean_abs_on_stroke(r: &TaskResult, column: &str) -> f64 {
    let Some((a, b)) = r.stroke() else { return f64::NAN };
    let (t, v) = (r.column("time_s"), r.column(column));
    let x: Vec<f64> = t.iter().zip(v).filter(|(t, _)| **t >= a && **t <= b).map(|(_, v)| v.abs()).collect();
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

pub(crate) fn judge_controlled(m: Option<ForceMetrics>, without: Option<ForceMetrics>) -> Verdict {
    match m {
        Some(m) => Verdict::check(
            m.error_pct <= 1.0 && without.is_some_and(|w| m.std < w.std),
            "error above 1 %, or a std not below the uncontrolled run's",
        ),
        None => Verdict::not_measured("no stroke"),
    }
}

pub(crate) fn judge_uncontrolled(m: Option<ForceMetrics>) -> Verdict {
    match m {
        Some(m) => Verdict::check(
            m.error_pct > 20.0,
            format!("error {:.2} %: where the program's plate is right, position control holds the force", m.error_pct),
        ),
        None => Verdict::not_measured("no stroke"),
    }
}

/// §6.3: F_y grows with F_z, `(at 5 N, at 10 N)`.
pub(crate) fn judge_grows((at5, at10): (f64, f64)) -> Verdict {
    Verdict::check(at10 >= 1.5 * at5 && at10 > 0.05, format!("|F_y| {at5:.2} -> {at10:.2} N"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranking_orders_by_total() {
        assert_eq!(ranking(&["a", "b", "c"], &[1.0, 3.0, 2.0]), "b 3.00 > c 2.00 > a 1.00");
    }

    #[test]
    fn points_are_thinned() {
        let mut t = forcectl_sim::trace::Trace::new(&["time_s", "x"]);
        for k in 0..10 {
            t.push(&[k as f64, 2.0 * k as f64]);
        }
        let r = TaskResult {
            trace: t,
            events: vec![],
            outcome: forcectl_sim::scenario::task::Outcome::Completed,
            period: 1.0,
        };
        assert_eq!(points(&r, "x", 5), [(0.0, 0.0), (2.0, 4.0), (4.0, 8.0), (6.0, 12.0), (8.0, 16.0)]);
    }
}
