//! The claims of Nemec & Zlajpah 1994: the root-locus design of §2.1
//! (Fig. 2), the 20 ms delay of §3, fixed against adaptive gain when the
//! stiffness rises (Fig. 5, 6) or falls (§2.3), the multi-joint case of §2.2
//! and the deburring task of §4 (Fig. 8, 9).
//!
//! Every verdict is computed by a `judge_*` function from measured values;
//! the `measure_*` functions take the parameters a variant changes (the
//! stiffness, the PI zero, the delay, the rise, the gain mode, the
//! program), so that `can_fail` runs them with the mechanism of the claim
//! switched off.

use forcectl::timing::{KnotVelocity, TimingConfig};
use forcectl_cli::program::cells::{CellRun, Fig9};
use forcectl_log::{Axes, ControllerSample, Event, ForceSample, JointSample, LogWriter};
use forcectl_sim::design::{DiscreteTf, ForceLoop, ForcePath, joint_loop_tf};
use forcectl_sim::plant::{JointParams, TfPlant};
use forcectl_sim::scenario::critical::bounce_threshold;
use forcectl_sim::scenario::deburr::DeburrConfig;
use forcectl_sim::scenario::delay::{DelayMeasurement, measure_delay};
use forcectl_sim::scenario::stiffness::{
    CHANGE_AT_NS, ChangeOutcome, Experiment, FALL_FACTOR, HELD_FORCE, RISE_FACTOR, TEST_FORCE, XI,
};
use forcectl_sim::scenario::{AdaptiveResult, GainMode, NOMINAL_STIFFNESS, Riko106Plant, RiseOutcome};
use forcectl_sim::sensor::ForceSensorConfig;

use super::{Claim, Context, Row, Verdict};
use crate::commands::sig;
use crate::error::CliError;
use crate::locus::{DesignSummary, locus, summarize};
use crate::plot::{ADAPTIVE, FIXED, Panel, REFERENCE, Series, TRUTH, root_locus_svg, time_series_svg};

/// The paper's PI zero (§2.1 table).
pub(crate) const PAPER_XI: f64 = 0.997;
/// The paper's critical gain, rad/N (§2.1).
const PAPER_CRITICAL: f64 = 0.132;
/// The paper's gain for ζ = 0.5, rad/N (§2.1).
const PAPER_DESIGN: f64 = 0.06;
/// The paper's loop delay, s (§3).
const PAPER_DELAY_NS: u64 = 20_000_000;

/// The claims, in the order of the table.
pub(crate) const CLAIMS: [Claim; 10] = [
    Claim { id: "nz94.fig2-root-locus", title: "root-locus design of the force loop (§2.1, Fig. 2)", run: root_locus },
    Claim { id: "nz94.s2-antialias", title: "the anti-alias filter and the loop's stability (§2)", run: antialias },
    Claim { id: "nz94.s3-delay", title: "delay of the split timing (§3)", run: delay },
    Claim {
        id: "nz94.s2.3-smaller-delay",
        title: "smaller delays against a stiffer contact (§2.3)",
        run: smaller_delay,
    },
    Claim {
        id: "nz94.fig5-stiffness-rise",
        title: "fixed vs adaptive gain after a stiffness rise (Fig. 5)",
        run: rise,
    },
    Claim { id: "nz94.fig6-estimated-gain", title: "estimated gain after the rise (Fig. 6)", run: estimated_gain },
    Claim { id: "nz94.s2.3-stiffness-fall", title: "fixed vs adaptive gain after a stiffness fall (§2.3)", run: fall },
    Claim {
        id: "nz94.eq17-model-following",
        title: "the adaptive loop follows the reference model (eq. 17-18)",
        run: model_following,
    },
    Claim { id: "nz94.s2.2-multi-joint", title: "multi-joint loop vs single-joint design (§2.2)", run: multi_joint },
    Claim { id: "nz94.fig9-deburring", title: "deburring with Fig. 8's program (§3, §4, Fig. 9)", run: deburring },
];

/// Results shared between claims (the rise runs feed Fig. 5 and Fig. 6).
#[derive(Default)]
pub(crate) struct Cache {
    experiments: Vec<(Riko106Plant, u64, Experiment)>,
    rises: Vec<(Riko106Plant, u64, RiseOutcome)>,
    /// Bounce threshold of the split-timing joint at ξ = 0.997, over K_crit.
    joint_threshold: Option<Option<f64>>,
}

fn joint_threshold(ctx: &mut Context) -> Result<Option<f64>, CliError> {
    if let Some(t) = ctx.cache.joint_threshold {
        return Ok(t);
    }
    let t = bounce_threshold(Riko106Plant::Joint, PAPER_XI, 1.0, 2.0, 0.02)?;
    ctx.cache.joint_threshold = Some(t);
    Ok(t)
}

fn experiment(ctx: &mut Context, plant: Riko106Plant, xi: f64) -> Result<Experiment, CliError> {
    let key = xi.to_bits();
    if let Some((_, _, e)) = ctx.cache.experiments.iter().find(|(p, k, _)| *p == plant && *k == key) {
        return Ok(*e);
    }
    let e = Experiment::new(plant, xi)?;
    ctx.cache.experiments.push((plant, key, e));
    Ok(e)
}

fn rise_outcome(ctx: &mut Context, plant: Riko106Plant, xi: f64) -> Result<RiseOutcome, CliError> {
    let key = xi.to_bits();
    if let Some((_, _, r)) = ctx.cache.rises.iter().find(|(p, k, _)| *p == plant && *k == key) {
        return Ok(r.clone());
    }
    let r = experiment(ctx, plant, xi)?.rise()?;
    ctx.cache.rises.push((plant, key, r.clone()));
    Ok(r)
}

/// File-name tag of a plant.
fn tag(plant: Riko106Plant) -> &'static str {
    match plant {
        Riko106Plant::Printed => "printed",
        Riko106Plant::Joint => "joint",
    }
}

fn pct(x: f64) -> String {
    format!("{:+.1} %", 100.0 * x)
}

// ---------------------------------------------------------------------------
// Fig. 2: the root locus.

/// Relative tolerance of a printed gain: half a unit of its last digit,
/// plus how far the 4-decimal rounding of the printed `G(z)` can move it
/// (the worst case, each coefficient moved by half a unit of its last
/// printed digit, summed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Tolerance {
    /// Of the critical gain 0.132.
    pub(crate) critical: f64,
    /// Of the ζ = 0.5 gain 0.06.
    pub(crate) design: f64,
}

/// Half a unit of the last printed digit of a coefficient of the printed
/// `G(z)`, e.g. 5e-5 for 0.0221 or 1.4488, 5e-6 for 0.00007.
fn half_unit(c: f64) -> f64 {
    // Printed to 4 decimals, or to the first significant digit below 1e-4.
    if c == 0.0 || c == 1.0 {
        0.0
    } else if c.abs() >= 1e-4 {
        5e-5
    } else {
        5e-6
    }
}

/// The [`Tolerance`] of the paper's gains, from the printed `G(z)`.
pub(crate) fn tolerance() -> Result<Tolerance, CliError> {
    let tf = TfPlant::riko106().tf();
    let base = summarize(&ForceLoop::new(tf.clone(), NOMINAL_STIFFNESS, PAPER_XI)?, 0.5)?;
    let (mut dc, mut dd) = (0.0, 0.0);
    for which in 0..tf.num.len() + tf.den.len() {
        let mut t = tf.clone();
        let c = if which < tf.num.len() { &mut t.num[which] } else { &mut t.den[which - tf.num.len()] };
        let h = half_unit(*c);
        if h == 0.0 {
            continue;
        }
        *c += h;
        let s = summarize(&ForceLoop::new(t, NOMINAL_STIFFNESS, PAPER_XI)?, 0.5)?;
        dc += (s.critical / base.critical - 1.0).abs();
        dd += (s.design / base.design - 1.0).abs();
    }
    Ok(Tolerance { critical: 0.0005 / PAPER_CRITICAL + dc, design: 0.005 / PAPER_DESIGN + dd })
}

/// The design of one plant: its root-locus numbers.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LocusClaim {
    /// What it was run on.
    pub(crate) what: String,
    /// The critical and ζ = 0.5 gains.
    pub(crate) summary: DesignSummary,
    /// The loop.
    pub(crate) lp: ForceLoop,
}

/// The root-locus design of `tf` at `k_se`, `xi`.
pub(crate) fn measure_locus(what: &str, tf: DiscreteTf, k_se: f64, xi: f64) -> Result<LocusClaim, CliError> {
    let lp = ForceLoop::new(tf, k_se, xi)?;
    Ok(LocusClaim { what: what.into(), summary: summarize(&lp, 0.5)?, lp })
}

/// §2.1: "The gain K_f where system becomes unstable is 0.132 rad/N".
pub(crate) fn judge_critical(c: &LocusClaim, tol: &Tolerance) -> Verdict {
    let f = c.summary.critical / PAPER_CRITICAL;
    Verdict::check((f - 1.0).abs() <= tol.critical, format!("{f:.3}x the printed gain"))
}

/// §2.1: "suitable gain at dominant damping factor ζ = 0.5 is 0.06 rad/N".
pub(crate) fn judge_design(c: &LocusClaim, tol: &Tolerance) -> Verdict {
    let f = c.summary.design / PAPER_DESIGN;
    Verdict::check((f - 1.0).abs() <= tol.design, format!("{f:.3}x the printed gain"))
}

/// The ratio the two printed gains imply, 0.132/0.06 with both roundings.
pub(crate) fn ratio_range(tol: &Tolerance) -> (f64, f64) {
    let r = PAPER_CRITICAL / PAPER_DESIGN;
    (r * (1.0 - tol.critical) / (1.0 + tol.design), r * (1.0 + tol.critical) / (1.0 - tol.design))
}

/// The ratio of the two gains, which does not depend on `K_se`.
pub(crate) fn judge_ratio(c: &LocusClaim, tol: &Tolerance) -> Verdict {
    let (lo, hi) = ratio_range(tol);
    let r = c.summary.ratio();
    Verdict::check((lo..=hi).contains(&r), format!("{r:.2}, outside {lo:.2}-{hi:.2}"))
}

/// The joint model of eq. 5–8 with the tracking feed-forward, seen through
/// the anti-alias filter and a loop delay of `delay_ns`.
pub(crate) fn joint_tf(params: &JointParams, delay_ns: u64) -> Result<DiscreteTf, CliError> {
    Ok(joint_loop_tf(params, &ForcePath { delay_ns, ..ForcePath::riko106() })?)
}

fn root_locus(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "nz94.fig2-root-locus";
    let tol = tolerance()?;
    let (lo, hi) = ratio_range(&tol);
    let mut rows = Vec::new();
    let printed =
        measure_locus("printed G(z), K_se = 350 N/rad", TfPlant::riko106().tf(), NOMINAL_STIFFNESS, PAPER_XI)?;
    let l = locus(&printed.lp, &printed.summary)?;
    ctx.write(
        "figures/fig2_root_locus_printed.svg",
        root_locus_svg(&l, "Fig. 2: root locus, printed G(z), K_se = 350 N/rad, xi = 0.997", 0.5)?.as_bytes(),
    )?;
    ctx.write("traces/fig2_root_locus_printed.csv", l.to_csv().as_bytes())?;
    let ideal = Riko106Plant::joint_params();
    let joint20 = measure_locus(
        "joint model of eq. 5-8 (K_ff = K_t/n, a/(s+a), ZOH), §3's 20 ms delay",
        joint_tf(&ideal, PAPER_DELAY_NS)?,
        NOMINAL_STIFFNESS,
        PAPER_XI,
    )?;
    let lj = locus(&joint20.lp, &joint20.summary)?;
    ctx.write(
        "figures/fig2_root_locus_joint.svg",
        root_locus_svg(&lj, "Fig. 2 on the joint model (K_ff = K_t/n, a/(s+a), 20 ms), xi = 0.997", 0.5)?.as_bytes(),
    )?;
    ctx.write("traces/fig2_root_locus_joint.csv", lj.to_csv().as_bytes())?;
    let joint10 = measure_locus(
        "joint model, the one sample of delay §2.1 states",
        joint_tf(&ideal, 10_000_000)?,
        NOMINAL_STIFFNESS,
        PAPER_XI,
    )?;
    let table = measure_locus(
        "joint model with the table's K_v = 15900 as feed-forward, one sample of delay",
        joint_tf(&JointParams::riko106(), 10_000_000)?,
        NOMINAL_STIFFNESS,
        PAPER_XI,
    )?;
    let crit_text = format!("|K_crit/0.132 - 1| <= {:.2} %", 100.0 * tol.critical);
    let paper_crit = "\"The gain K_f where system becomes unstable is 0.132 rad/N\" (§2.1, for the printed G(z), K_se = 350, xi = 0.997)";
    for c in [&printed, &joint20, &joint10, &table] {
        rows.push(Row::new(
            id,
            format!("critical gain, {}", c.what),
            paper_crit,
            crit_text.clone(),
            format!("{} rad/N (pole at z = {:.3})", sig(c.summary.critical, 4), c.summary.critical_pole.re),
            judge_critical(c, &tol),
        ));
    }
    rows.push(Row::new(
        id,
        format!("gain for zeta = 0.5, {}", printed.what),
        "\"suitable gain at dominant damping factor zeta = 0.5 is 0.06 rad/N\" (§2.1)",
        format!("|K/0.06 - 1| <= {:.1} % (one significant digit, and the G(z) rounding)", 100.0 * tol.design),
        format!("{} rad/N", sig(printed.summary.design, 4)),
        judge_design(&printed, &tol),
    ));
    for c in [&printed, &joint20, &joint10] {
        rows.push(Row::new(
            id,
            format!("critical / zeta = 0.5 gain ratio (independent of K_se), {}", c.what),
            "0.132 and 0.06 rad/N (§2.1): 2.2",
            format!("{lo:.2}-{hi:.2}, the two printed gains with their roundings"),
            sig(c.summary.ratio(), 3),
            judge_ratio(c, &tol),
        ));
    }
    Ok(rows)
}

// ---------------------------------------------------------------------------
// §2: the anti-alias filter.

/// §2: "In order to improve the stability, first order anti alias filter
/// was used in the force feedback loop": the critical gain with the filter
/// above the one without.
pub(crate) fn judge_filter(with: f64, without: f64) -> Verdict {
    Verdict::check(
        with > without,
        format!(
            "the filter lowers the critical gain to {:.2}x: in a noise-free loop its lag only costs margin",
            with / without
        ),
    )
}

fn antialias(_ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "nz94.s2-antialias";
    let ideal = Riko106Plant::joint_params();
    let at = |a: f64| -> Result<f64, CliError> {
        critical_gain(joint_loop_tf(&ideal, &ForcePath { antialias_pole: a, ..ForcePath::riko106() })?)
    };
    let (with, without) = (at(50.0)?, at(1e5)?);
    Ok(vec![Row::new(
        id,
        "joint model (K_ff = K_t/n, ZOH, 20 ms), xi = 0.997: critical gain with a/(s+a), a = 50 rad/s, and with \
         the pole at 1e5 rad/s (filter removed)",
        "\"In order to improve the stability, first order anti alias filter was used in the force feedback loop\" (§2)",
        "critical gain with the filter above the one without",
        format!("{} rad/N with, {} rad/N without", sig(with, 4), sig(without, 4)),
        judge_filter(with, without),
    )])
}

// ---------------------------------------------------------------------------
// §3: the delay of the split timing.

/// §3: "a delay of 0.02 s appears in the force feedback loop". The axis CPU
/// samples every 1.6 ms, so a set-point step is seen at the first axis
/// tick at or after its instant: 20 ms up to one axis period later.
pub(crate) fn judge_delay(m: &DelayMeasurement) -> Verdict {
    let (lo, hi) = m.step_range_ns();
    let axis = m.timing.axis_period_ns;
    let ramp_ok = (m.ramp_lag_ns - PAPER_DELAY_NS as f64).abs() < 1e3;
    Verdict::check(
        lo >= PAPER_DELAY_NS && hi < PAPER_DELAY_NS + axis && ramp_ok,
        format!("not within one axis tick of 20 ms (ramp lag {:.1} ms)", m.ramp_lag_ns * 1e-6),
    )
}

fn delay(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "nz94.s3-delay";
    let m = measure_delay(TimingConfig::default(), KnotVelocity::Backward1)?;
    ctx.trace("traces/delay_step.csv", &m.trace)?;
    let (lo, hi) = m.step_range_ns();
    Ok(vec![Row::new(
        id,
        "loop delay of the split timing (10 ms main CPU, one tick of exchange, 1.6 ms axis CPU, cubic interpolation)",
        "\"Due to the interpolation algorithm and data exchange between the main and the axis CPU a delay of 0.02 s appears in the force feedback loop\" (§3)",
        "a set-point step reached 20.0 ms to one 1.6 ms axis tick later; a ramp followed 20.0 ms late",
        format!(
            "step reached {:.1}-{:.1} ms later ({} phases); ramp lag {:.3} ms",
            lo as f64 * 1e-6,
            hi as f64 * 1e-6,
            m.steps.len(),
            m.ramp_lag_ns * 1e-6
        ),
        judge_delay(&m),
    )])
}

// ---------------------------------------------------------------------------
// §2.3: smaller delays.

/// §2.3: bouncing on a stiffer contact "can be slightly reduced by
/// diminishing time delays in the force control loop": at a fixed gain the
/// loop stays stable up to a stiffness `K_crit K_se / K_f`, so the critical
/// gain must grow as the delay shrinks. `critical` in the order of
/// decreasing delay.
pub(crate) fn judge_smaller_delay(critical: &[f64]) -> Verdict {
    Verdict::check(
        critical.len() > 1 && critical.windows(2).all(|w| w[1] > w[0]),
        "the critical gain does not grow as the delay shrinks",
    )
}

/// The critical gain of `tf` at 350 N/rad, ξ = 0.997.
pub(crate) fn critical_gain(tf: DiscreteTf) -> Result<f64, CliError> {
    let lp = ForceLoop::new(tf, NOMINAL_STIFFNESS, PAPER_XI)?;
    Ok(lp.critical_gain(&forcectl_sim::design::GainSearch::default())?)
}

fn smaller_delay(_ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "nz94.s2.3-smaller-delay";
    let ideal = Riko106Plant::joint_params();
    let delays = [20_000_000, 10_000_000, 0];
    let mut critical = Vec::new();
    for d in delays {
        critical.push(critical_gain(joint_tf(&ideal, d)?)?);
    }
    let shown: Vec<String> =
        delays.iter().zip(&critical).map(|(d, k)| format!("{} ms: {}", d / 1_000_000, sig(*k, 4))).collect();
    Ok(vec![Row::new(
        id,
        "joint model (K_ff = K_t/n, a/(s+a), ZOH), xi = 0.997, loop delay 20, 10, 0 ms: the stiffness a fixed gain tolerates",
        "\"This problem can be slightly reduced by diminishing time delays in the force control loop\" (§2.3)",
        "the critical gain (the tolerated K_se at a fixed K_f) grows at each smaller delay",
        format!("critical gain {} rad/N: x{:.2} from 20 to 0 ms", shown.join(", "), critical[2] / critical[0]),
        judge_smaller_delay(&critical),
    )])
}

// ---------------------------------------------------------------------------
// Fig. 5 and 6: the stiffness rise.

/// Fig. 5: "the non-adaptive controller starts to bounce when environment
/// stiffness increases and goes to a limit cycle": contact lost in each
/// second after the rise.
pub(crate) fn judge_fixed_bounces(r: &RiseOutcome) -> Verdict {
    let lost: usize = r.fixed_losses_per_second.iter().sum();
    Verdict::check(
        r.fixed_losses_per_second.iter().all(|&n| n >= 1),
        format!("{lost} contact losses in the 3 s after the rise, not one in each second"),
    )
}

/// Fig. 5: "the adaptive controller quickly adjusts to the new environment
/// stiffness": no contact loss after the rise, within ±5 % of the force
/// within 1 s ("quickly": ours).
pub(crate) fn judge_adaptive_settles(r: &RiseOutcome) -> Verdict {
    let change_s = CHANGE_AT_NS as f64 * 1e-9;
    let losses = r.adaptive.losses_in(change_s, f64::INFINITY);
    Verdict::check(
        r.adaptive_settle_s.is_some_and(|s| s <= 1.0) && losses == 0,
        format!(
            "{}; {losses} contact losses",
            r.adaptive_settle_s.map_or("not within 5 % by the end".into(), |s| format!("within 5 % after {s:.2} s"))
        ),
    )
}

fn points(r: &AdaptiveResult, column: &str) -> Vec<(f64, f64)> {
    r.column("time_s").iter().copied().zip(r.column(column).iter().copied()).collect()
}

fn force_panel(fixed: &AdaptiveResult, adaptive: &AdaptiveResult, extra: Option<(&str, &AdaptiveResult)>) -> Panel {
    let mut series = vec![
        Series { name: "F_d".into(), colour: REFERENCE, points: points(adaptive, "force_ref_n") },
        Series { name: "fixed gain".into(), colour: FIXED, points: points(fixed, "force_n") },
        Series { name: "adaptive gain".into(), colour: ADAPTIVE, points: points(adaptive, "force_n") },
    ];
    if let Some((name, r)) = extra {
        series.insert(1, Series { name: name.into(), colour: TRUTH, points: points(r, "force_n") });
    }
    let top = fixed.max_force.max(adaptive.max_force).min(4.0 * TEST_FORCE);
    Panel {
        y_label: "force (N)".into(),
        series,
        marks: vec![CHANGE_AT_NS as f64 * 1e-9],
        y_range: Some((0.0, top * 1.05)),
    }
}

/// The MCAP log of a run: force, joints, controller state and the events.
fn write_log(ctx: &mut Context, rel: &str, r: &AdaptiveResult, change: &str) -> Result<(), CliError> {
    let path = ctx.path(rel)?;
    let mut log = LogWriter::create(&path)?;
    let col = |n: &str| r.column(n).to_vec();
    let (t, f_d, f, u, q) =
        (col("time_s"), col("force_ref_n"), col("force_n"), col("command_rad"), col("position_rad"));
    let (k, g, lambda, p, upd, contact) = (
        col("estimate_n_per_rad"),
        col("gain_rad_per_n"),
        col("lambda"),
        col("covariance"),
        col("updating"),
        col("contact"),
    );
    let one = |v: f64| Axes::from_iter([v]);
    let mut changed = false;
    let mut was_in_contact = false;
    for i in 0..t.len() {
        let ns = (t[i] * 1e9).round() as u64;
        if !changed && ns >= CHANGE_AT_NS {
            log.write_event(ns, &Event::message(change.to_string()))?;
            changed = true;
        }
        let in_contact = contact[i] > 0.5;
        if in_contact != was_in_contact {
            log.write_event(ns, &Event::phase(if in_contact { "contact" } else { "contact lost" }))?;
            was_in_contact = in_contact;
        }
        log.write_force(
            ns,
            &ForceSample { measured: one(f[i]), reference: one(f_d[i]), conditioned: one(f[i]), sensor_fault: false },
        )?;
        log.write_joints(ns, &JointSample { q: one(q[i]), q_d: one(u[i]), ..Default::default() })?;
        log.write_controller(
            ns,
            &ControllerSample {
                u: one(u[i]),
                force_error: one(f_d[i] - f[i]),
                k_se: one(k[i]),
                k_se_cov: one(p[i]),
                k_f: one(g[i]),
                lambda: lambda[i],
                estimator_updating: upd[i] > 0.5,
                guard_fault: false,
                sensor_fault: false,
            },
        )?;
    }
    log.finish()?;
    Ok(())
}

const FIG5_FIXED: &str = "\"the non-adaptive controller starts to bounce when environment stiffness increases and goes to a limit cycle\" (§2.3, Fig. 5)";
const FIG5_ADAPTIVE: &str =
    "\"the adaptive controller quickly adjusts to the new environment stiffness\" (§2.3, Fig. 5)";
const FIG5_FIXED_CRITERION: &str = "contact lost in each of the 3 s after the rise";
const FIG5_ADAPTIVE_CRITERION: &str =
    "no contact loss after the rise; within 5 % of 70 N within 1 s (\"quickly\": ours)";

fn rise_rows(id: &'static str, r: &RiseOutcome, what: &str) -> [Row; 2] {
    let per_s: Vec<String> = r.fixed_losses_per_second.iter().map(|n| n.to_string()).collect();
    let change_s = CHANGE_AT_NS as f64 * 1e-9;
    [
        Row::new(
            id,
            format!("{what}: fixed K_f = {} rad/N", sig(r.design.gain, 4)),
            FIG5_FIXED,
            FIG5_FIXED_CRITERION,
            format!("contact lost {} times in each second after the rise", per_s.join(", ")),
            judge_fixed_bounces(r),
        ),
        Row::new(
            id,
            format!("{what}: adaptive gain"),
            FIG5_ADAPTIVE,
            FIG5_ADAPTIVE_CRITERION,
            format!(
                "{}; {} contact losses; {:.1} N at 5 s",
                r.adaptive_settle_s.map_or("never within 5 % of 70 N".into(), |s| format!("within 5 % after {s:.2} s")),
                r.adaptive.losses_in(change_s, f64::INFINITY),
                r.adaptive.last("force_n")
            ),
            judge_adaptive_settles(r),
        ),
    ]
}

fn rise(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "nz94.fig5-stiffness-rise";
    let mut rows = Vec::new();
    let (k0, k1) = (NOMINAL_STIFFNESS, NOMINAL_STIFFNESS * RISE_FACTOR);
    for xi in [PAPER_XI, XI] {
        for plant in Riko106Plant::ALL {
            let r = rise_outcome(ctx, plant, xi)?;
            let t = if xi == XI { tag(plant).to_string() } else { format!("xi0.997_{}", tag(plant)) };
            let title =
                format!("Fig. 5: {}, stiffness {k0} -> {k1} N/rad at 2 s (xi = {xi}, zeta = 0.5)", plant.name());
            ctx.write(
                &format!("figures/fig5_stiffness_rise_{t}.svg"),
                time_series_svg(&title, &[force_panel(&r.fixed, &r.adaptive, None)])?.as_bytes(),
            )?;
            ctx.trace(&format!("traces/rise_{t}_fixed.csv"), &r.fixed.trace)?;
            ctx.trace(&format!("traces/rise_{t}_adaptive.csv"), &r.adaptive.trace)?;
            if xi == XI {
                write_log(
                    ctx,
                    &format!("logs/rise_{t}_adaptive.mcap"),
                    &r.adaptive,
                    &format!("stiffness {k0} -> {k1} N/rad, force continuous"),
                )?;
            }
            let whose = if xi == PAPER_XI { "paper's xi = 0.997" } else { "OUR xi = 0.8" };
            rows.extend(rise_rows(id, &r, &format!("{}, {whose}, {k0} -> {k1} N/rad (x4: OURS)", plant.name())));
        }
    }
    // What it takes to bounce at the paper's xi: the fixed loop passes its
    // critical gain once the rise exceeds K_crit/K_design (the gain enters
    // as K_f K_se), times where the split-timing joint really bounces.
    let ex = experiment(ctx, Riko106Plant::Joint, PAPER_XI)?;
    let threshold = joint_threshold(ctx)?;
    if let Some(t) = threshold {
        let need = t * ex.design.critical_gain / ex.design.gain;
        let factor = (need * 2.0).ceil() / 2.0;
        let r = ex.rise_with(factor, GainMode::Adaptive)?;
        ctx.trace("traces/rise_xi0.997_joint_larger_fixed.csv", &r.fixed.trace)?;
        rows.extend(rise_rows(
            id,
            &r,
            &format!(
                "joint, split timing, paper's xi = 0.997, a x{factor} rise (OURS: bounces from x{need:.2} = {t:.2} K_crit \
                 / K_design; the paper gives 4 N/mm, not the nominal)"
            ),
        ));
    }
    Ok(rows)
}

/// Fig. 6: "The adaptive controller estimates correct gain": the estimate
/// at the end within 5 % of the new stiffness (ours: the paper prints no
/// number).
pub(crate) fn judge_estimate(adaptive: &AdaptiveResult, truth: f64) -> Verdict {
    let err = adaptive.last("estimate_n_per_rad") / truth - 1.0;
    Verdict::check(err.abs() < 0.05, format!("the estimate is {} off", pct(err)))
}

fn estimated_gain(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "nz94.fig6-estimated-gain";
    let mut rows = Vec::new();
    let truth = NOMINAL_STIFFNESS * RISE_FACTOR;
    for plant in Riko106Plant::ALL {
        let r = rise_outcome(ctx, plant, XI)?;
        let a = &r.adaptive;
        let gains = Panel {
            y_label: "K_f (rad/N)".into(),
            series: vec![
                Series { name: "fixed K_f".into(), colour: FIXED, points: points(&r.fixed, "gain_rad_per_n") },
                Series {
                    name: "adaptive K_f = K_0 / K_se estimate".into(),
                    colour: ADAPTIVE,
                    points: points(a, "gain_rad_per_n"),
                },
            ],
            marks: vec![CHANGE_AT_NS as f64 * 1e-9],
            y_range: Some((0.0, r.design.gain * 1.3)),
        };
        let estimate = Panel {
            y_label: "K_se (N/rad)".into(),
            series: vec![
                Series { name: "true K_se".into(), colour: TRUTH, points: points(a, "stiffness_n_per_rad") },
                Series { name: "estimate".into(), colour: ADAPTIVE, points: points(a, "estimate_n_per_rad") },
            ],
            marks: vec![CHANGE_AT_NS as f64 * 1e-9],
            y_range: Some((0.0, truth * 1.3)),
        };
        let title = format!("Fig. 6: {}, estimated gain and stiffness after the rise", plant.name());
        ctx.write(
            &format!("figures/fig6_estimated_gain_{}.svg", tag(plant)),
            time_series_svg(&title, &[gains, estimate])?.as_bytes(),
        )?;
        let k_end = a.last("estimate_n_per_rad");
        rows.push(Row::new(
            id,
            format!(
                "{}: estimated stiffness after {} -> {truth} N/rad (OUR xi = 0.8)",
                plant.name(),
                NOMINAL_STIFFNESS
            ),
            "\"The adaptive controller estimates correct gain and is stable\" (§2.3, Fig. 6, on the robot)",
            "estimate at 5 s within 5 % of the true stiffness (5 %: ours)",
            format!(
                "estimate {:.0} N/rad ({}); K_f -> {} rad/N = K_0/estimate",
                k_end,
                pct(k_end / truth - 1.0),
                sig(a.last("gain_rad_per_n"), 4)
            ),
            judge_estimate(&r.adaptive, truth),
        ));
    }
    Ok(rows)
}

// ---------------------------------------------------------------------------
// §2.3: the stiffness fall.

/// §2.3: the response is too slow when the real stiffness is lower than
/// the expected one, and the adaptive loop solves it: the fixed gain's
/// 10–90 % rise time at least 1.5 times the nominal's, the adaptive one's
/// within 20 % of it (1.5 and 20 %: ours).
pub(crate) fn judge_fall(c: &ChangeOutcome) -> Verdict {
    let rt = |s: &forcectl_sim::scenario::TestStep| s.metrics.rise_time;
    let ok = match (rt(&c.nominal_step), rt(&c.fixed_step), rt(&c.adaptive_step)) {
        (Some(n), f, Some(a)) => (a / n - 1.0).abs() <= 0.2 && f.is_none_or(|f| f >= 1.5 * n),
        _ => false,
    };
    Verdict::check(ok, "adaptive not within 20 % of nominal, or fixed not 1.5x slower")
}

fn fall(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "nz94.s2.3-stiffness-fall";
    let mut rows = Vec::new();
    for plant in Riko106Plant::ALL {
        let c = experiment(ctx, plant, XI)?.fall()?;
        let t = tag(plant);
        let title = format!(
            "{}: stiffness {} -> {} N/rad at 2 s, step {HELD_FORCE} -> {TEST_FORCE} N at 3 s",
            plant.name(),
            NOMINAL_STIFFNESS,
            NOMINAL_STIFFNESS * FALL_FACTOR
        );
        let panel = force_panel(&c.fixed, &c.adaptive, Some(("nominal stiffness, fixed gain", &c.nominal)));
        ctx.write(&format!("figures/stiffness_fall_{t}.svg"), time_series_svg(&title, &[panel])?.as_bytes())?;
        ctx.trace(&format!("traces/fall_{t}_nominal.csv"), &c.nominal.trace)?;
        ctx.trace(&format!("traces/fall_{t}_fixed.csv"), &c.fixed.trace)?;
        ctx.trace(&format!("traces/fall_{t}_adaptive.csv"), &c.adaptive.trace)?;
        let rt = |s: &forcectl_sim::scenario::TestStep| s.metrics.rise_time;
        let show = |x: Option<f64>| x.map_or("none".into(), |v| format!("{v:.3} s"));
        rows.push(Row::new(
            id,
            format!(
                "{}: 10-90 % rise of a {HELD_FORCE} -> {TEST_FORCE} N step after {} -> {} N/rad (OUR xi = 0.8)",
                plant.name(),
                NOMINAL_STIFFNESS,
                NOMINAL_STIFFNESS * FALL_FACTOR
            ),
            "\"the response of the force control may be [too slow] when the expected stiffness is [greater] than \
             real stiffness ... can be efficiently solved by the adaptive control loop\" (§2.3; the printed sentence \
             has the two stiffnesses the other way round)",
            "fixed >= 1.5x the nominal rise time; adaptive within 20 % of it (ours)",
            format!(
                "nominal {}; fixed {}; adaptive {}",
                show(rt(&c.nominal_step)),
                show(rt(&c.fixed_step)),
                show(rt(&c.adaptive_step))
            ),
            judge_fall(&c),
        ));
    }
    Ok(rows)
}

// ---------------------------------------------------------------------------
// Eq. 17-18: model following.

/// Largest deviation of `run`'s force from the reference model's (the
/// nominal loop, `K_f K_se = K_0`) over the test step, as a fraction of the
/// step.
pub(crate) fn model_deviation(model: &AdaptiveResult, run: &AdaptiveResult) -> f64 {
    let from = forcectl_sim::scenario::stiffness::TEST_AT_NS as f64 * 1e-9;
    let (t, fm, f) = (model.column("time_s"), model.column("force_n"), run.column("force_n"));
    let worst = t.iter().zip(fm.iter().zip(f)).filter(|(t, _)| **t >= from).map(|(_, (a, b))| (a - b).abs());
    worst.fold(0.0, f64::max) / (TEST_FORCE - HELD_FORCE)
}

/// Eq. 17-18: "the proposed adaptive control satisfies the criteria for the
/// perfect linear model following control": after the stiffness has
/// changed, the adaptive loop's step follows the reference model's within
/// 5 % of the step (ours).
pub(crate) fn judge_model_following(deviation: f64) -> Verdict {
    Verdict::check(deviation <= 0.05, format!("{:.0} % of the step off the reference model", 100.0 * deviation))
}

fn model_following(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "nz94.eq17-model-following";
    let mut rows = Vec::new();
    for plant in Riko106Plant::ALL {
        let c = experiment(ctx, plant, XI)?.change(RISE_FACTOR)?;
        let (a, f) = (model_deviation(&c.nominal, &c.adaptive), model_deviation(&c.nominal, &c.fixed));
        rows.push(Row::new(
            id,
            format!(
                "{}: 70 -> 80 N step 1 s after {} -> {} N/rad, against the nominal loop (K_0 = K_f K_se) (OUR xi = 0.8)",
                plant.name(),
                NOMINAL_STIFFNESS,
                NOMINAL_STIFFNESS * RISE_FACTOR
            ),
            "\"It can easily be verified that the proposed adaptive control satisfies the criteria for the perfect \
             linear model following control\" (§2.3, eq. 17-18: F_m = G K_0 x)",
            "largest |F - F_m| over the step <= 5 % of the step (ours)",
            format!("adaptive {:.1} %, fixed gain {:.0} % of the step", 100.0 * a, 100.0 * f),
            judge_model_following(a),
        ));
    }
    Ok(rows)
}

// ---------------------------------------------------------------------------
// §2.2: the multi-joint loop against the single-joint design.

/// `K_sq,ii / K_p,i` of each joint, with the gears scaled by `gear` (1: the
/// arm's; the servo keeps its dynamics, so `K_p,i` scales with the rigid
/// inertia `M_i + gear² B_i`).
pub(crate) fn coupling(r: &forcectl_sim::scenario::multijoint::MultiJointResult, gear: f64) -> Vec<f64> {
    (0..6)
        .map(|i| {
            let (m, b) = (r.link_inertia[i], r.motor_inertia[i]);
            r.k_sq[(i, i)] / (r.servo_kp[i] / (m + b) * (m + gear * gear * b))
        })
        .collect()
}

/// Eq. 13: "the influence of the last term in the Eq. 13 is almost
/// negligible": each joint's contact stiffness `K_sq,ii` below 10 % of its
/// servo's `K_p,i` (10 %: ours).
pub(crate) fn judge_coupling(rel: &[f64]) -> Verdict {
    let max = rel.iter().copied().fold(0.0, f64::max);
    Verdict::check(max < 0.1, format!("a joint's contact stiffness is {:.0} % of its servo's", 100.0 * max))
}

fn multi_joint(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    use forcectl_sim::scenario::deburr::riko_arm;
    use forcectl_sim::scenario::multijoint::{MultiJointConfig, multijoint_step};
    let id = "nz94.s2.2-multi-joint";
    let arm = riko_arm()?;
    let r = multijoint_step(&arm, &MultiJointConfig::default())
        .map_err(|e| CliError::Usage(format!("the multi-joint step: {e}")))?;
    ctx.trace("traces/multijoint_single.csv", &r.single_trace)?;
    ctx.trace("traces/multijoint_coupled.csv", &r.coupled_trace)?;
    ctx.trace("traces/multijoint_arm.csv", &r.multi_trace)?;
    let pts = |tr: &forcectl_sim::trace::Trace| -> Vec<(f64, f64)> {
        let (t, f) = (tr.column("time_s").unwrap_or_default(), tr.column("force_n").unwrap_or_default());
        t.iter().copied().zip(f.iter().copied()).collect()
    };
    let panel = Panel {
        y_label: "force (N)".into(),
        series: vec![
            Series { name: "single joint 3 (design model)".into(), colour: TRUTH, points: pts(&r.single_trace) },
            Series { name: "single joint, arm's compliance".into(), colour: FIXED, points: pts(&r.coupled_trace) },
            Series { name: "six-joint arm, split timing".into(), colour: ADAPTIVE, points: pts(&r.multi_trace) },
        ],
        marks: vec![MultiJointConfig::default().at_s],
        y_range: None,
    };
    ctx.write(
        "figures/multijoint_step.svg",
        time_series_svg("§2.2: 20 N step along the tool normal, RIKO-like arm vs the single-joint design", &[panel])?
            .as_bytes(),
    )?;
    let rel = r.relative_to_servo();
    let rise = |m: &forcectl_sim::metrics::StepMetrics| m.rise_time.unwrap_or(f64::NAN);
    let (s, m) = (rise(&r.single_step), rise(&r.multi_step));
    let rel_v = coupling(&r, 1.0);
    Ok(vec![
        Row::new(
            id,
            "eq. 13: K_sq = J^T K_sc J of the contact along the normal at location 1, against each joint's servo \
             stiffness (RIKO-like arm: OUR model)",
            "\"In our robot with high gear ratio the influence of the last term in the Eq. 13 is almost negligible\" (§2.2)",
            "max K_sq,ii / K_p,i < 0.1 (ours)",
            format!(
                "K_sq,ii / K_p,i <= {:.3}, sum {:.3} (joint 3 alone {:.3}); rank one, coupling {:.3}",
                rel.max(),
                rel.sum(),
                rel[2],
                r.largest_coupling()
            ),
            judge_coupling(&rel_v),
        ),
        Row::new(
            id,
            "eq. 15: 20 N step along the normal, K_f = K_0/K_se with K_0 of joint 3's root-locus design (OUR xi = 0.8)",
            "\"the results of the single-joint case are also valid for the multi-joint case\" (§2.2)",
            "10-90 % rise of the arm within 20 % of joint 3's design model (20 %: ours)",
            format!(
                "rise {m:.3} s (arm) vs {s:.3} s (design model): {:+.0} %; overshoot {:.1} % vs {:.1} %",
                100.0 * (m / s - 1.0),
                r.multi_step.overshoot_pct,
                r.single_step.overshoot_pct
            ),
            Verdict::check(
                (m / s - 1.0).abs() <= 0.2,
                format!(
                    "the contact loads joints 2-5 at once: the arm yields by {:.3} of the contact, joint 3 alone by {:.3}",
                    rel.sum(),
                    rel[2]
                ),
            ),
        ),
    ])
}

// ---------------------------------------------------------------------------
// §3, §4, Fig. 8-9: deburring.

/// Line 11 of Fig. 8.
pub(crate) const FIG8_FSEL: &str = "FSEL 0 1 0 0 2 3";
/// The same with the normal force's channel reversed.
pub(crate) const REVERSED_FSEL: &str = "FSEL 0 -1 0 0 2 3";

/// §3: "The negative parameter reverses the signal input sign": with
/// channel 1 reversed the loop no longer holds 70 N (it pushes on a force
/// of the wrong sign), with it as printed it does.
pub(crate) fn judge_reversal(printed: Option<&Fig9>, reversed: Option<&Fig9>) -> Verdict {
    let holds = |f: Option<&Fig9>| f.is_some_and(|f| f.metrics.band_outside <= CONSTANT_FORCE_BAND);
    Verdict::check(holds(printed) && !holds(reversed), "the reversed channel holds 70 N too")
}

/// Fig. 8's program as printed.
pub(crate) const DEBURRING_RRL: &str = include_str!("../../../../models/programs/deburring.rrl");

fn deburr_fail(e: &dyn std::fmt::Display) -> CliError {
    CliError::Usage(format!("the deburring run: {e}"))
}

/// One run of `source` on the deburring cell with `sensor`; `None` if the
/// run faulted or never crossed the bump.
pub(crate) fn deburr_run(source: &str, sensor: ForceSensorConfig) -> Result<Option<CellRun>, CliError> {
    let r = forcectl_cli::program::cells::run_deburr(source, &DeburrConfig { sensor, ..Default::default() })
        .map_err(|e| deburr_fail(&e))?;
    Ok(if r.result.is_ok() && r.fig9().is_some() { Some(r) } else { None })
}

/// The wrist sensor without the three causes §4 names: noise, resolution,
/// cross-coupling.
pub(crate) fn clean_sensor() -> ForceSensorConfig {
    use nalgebra::{Matrix6, Vector6};
    ForceSensorConfig {
        noise_std: Vector6::zeros(),
        resolution: Vector6::zeros(),
        coupling: Matrix6::identity(),
        ..DeburrConfig::default().sensor
    }
}

/// `source` without its lines that contain `what`.
pub(crate) fn without_line(source: &str, what: &str) -> String {
    source.lines().filter(|l| !l.contains(what)).map(|l| format!("{l}\n")).collect()
}

/// Fig. 9's metrics of a run, `None` if it faulted or did not cross.
pub(crate) fn fig9_of(r: &Option<CellRun>) -> Option<Fig9> {
    r.as_ref().and_then(CellRun::fig9)
}

/// Mean of the true contact force on the flat (from 1 s of tracking,
/// outside the bump ± 0.5 s), N.
pub(crate) fn true_flat_mean(r: &CellRun, f9: &Fig9) -> f64 {
    let c = r.trace.column("true_force_n").unwrap_or_default();
    let v: Vec<f64> = r
        .tracking_rows()
        .iter()
        .filter(|(t, _)| *t >= 1.0 && (*t < f9.change.0 - 0.5 || *t > f9.change.1 + 0.5))
        .map(|&(_, k)| c[k])
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// §3: CALIBRATE FS removes the sensor's offset and the tool's weight: the
/// true contact force on the flat within 1.5 N (three steps of the
/// sensor's resolution: ours) of 70 N. `None`: the run faulted.
pub(crate) fn judge_calibrated(true_mean: Option<f64>) -> Verdict {
    match true_mean {
        Some(m) => Verdict::check((m - 70.0).abs() <= 1.5, format!("the true force is {m:.2} N")),
        None => Verdict::not_measured("the run faulted or never crossed the bump"),
    }
}

/// The band about 70 N the constant-force rows hold the measured normal
/// force to outside the shape change, N (ours; the sensor's resolution is
/// 0.5 N).
const CONSTANT_FORCE_BAND: f64 = 3.0;

/// §4: "apply constant force 70 N": the measured normal force within
/// [`CONSTANT_FORCE_BAND`] of 70 N outside the shape change.
pub(crate) fn judge_constant_force(f: Option<&Fig9>) -> Verdict {
    match f {
        Some(f) => Verdict::check(
            f.metrics.band_outside <= CONSTANT_FORCE_BAND,
            format!("|F - 70| up to {:.1} N outside the shape change", f.metrics.band_outside),
        ),
        None => Verdict::not_measured("the run faulted or never crossed the bump"),
    }
}

/// Fig. 9 between t = 5 and 9 s: "the tracking of the sensor when change
/// in the shape of workpiece occur": at most 10 N off over the bump and
/// within 3 N again 0.5 s after it (ours).
pub(crate) fn judge_tracks_change(f: Option<&Fig9>) -> Verdict {
    match f {
        Some(f) => Verdict::check(
            f.metrics.peak_inside <= 10.0 && f.metrics.recovery.is_some_and(|r| r <= 0.5),
            "more than 10 N off, or not back within 3 N 0.5 s after the bump",
        ),
        None => Verdict::not_measured("the run faulted or never crossed the bump"),
    }
}

/// §4: the chattering "is caused mainly by poor resolution, cross-coupling
/// and noise of the sensor": without the three, the measured force's
/// variance on the flat falls below half its value ("mainly": more than
/// half of it).
pub(crate) fn judge_chatter(with: f64, without: f64) -> Verdict {
    Verdict::check(
        without * without < 0.5 * with * with,
        format!("{without:.3} N without the three causes against {with:.3} N with them: they are not the main cause"),
    )
}

fn deburring(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "nz94.fig9-deburring";
    let full = deburr_run(DEBURRING_RRL, DeburrConfig::default().sensor)?;
    let r = full.as_ref().ok_or_else(|| deburr_fail(&"the run with Fig. 8's program faulted"))?;
    let clean = deburr_run(DEBURRING_RRL, clean_sensor())?;
    ctx.trace("traces/fig9_deburring.csv", &r.trace)?;
    let rows = r.tracking_rows();
    let series = |name: &str, colour, column: &str| {
        let c = r.trace.column(column).unwrap_or_default();
        Series { name: name.into(), colour, points: rows.iter().map(|&(t, k)| (t, c[k])).collect() }
    };
    let f9 = r.fig9().ok_or_else(|| deburr_fail(&"the run did not cross the bump"))?;
    let fc = fig9_of(&clean);
    let marks = vec![f9.change.0, f9.change.1];
    let panels = [
        Panel {
            y_label: "normal force (N)".into(),
            series: vec![series("measured", ADAPTIVE, "force_n"), series("true", TRUTH, "true_force_n")],
            marks: marks.clone(),
            y_range: Some((55.0, 85.0)),
        },
        Panel {
            y_label: "wrist torque (N m)".into(),
            series: vec![series("about the tool axis (pitch)", FIXED, "pitch_nm"), series("yaw", ADAPTIVE, "yaw_nm")],
            marks,
            y_range: None,
        },
    ];
    ctx.write(
        "figures/fig9_deburring.svg",
        time_series_svg("Fig. 9: 70 N, 10 mm/s along the edge, a 4 mm bump; t from the start of tracking", &panels)?
            .as_bytes(),
    )?;
    // CALIBRATE FS: Fig. 8 without its line 9.
    let uncal = deburr_run(&without_line(DEBURRING_RRL, "CALIBRATE FS"), DeburrConfig::default().sensor)?;
    let m = f9.metrics;
    let clean_std = fc.as_ref().map_or(f64::NAN, |f| f.metrics.chatter_std);
    let with_mean = true_flat_mean(r, &f9);
    let without_mean = uncal.as_ref().and_then(|u| u.fig9().map(|f| true_flat_mean(u, &f)));
    // FSEL's negative entry: Fig. 8 with channel 1 reversed.
    let reversed = deburr_run(&DEBURRING_RRL.replace(FIG8_FSEL, REVERSED_FSEL), DeburrConfig::default().sensor)?;
    let rev = fig9_of(&reversed);
    Ok(vec![
        Row::new(
            id,
            "Fig. 8 verbatim on the RIKO-like arm (OUR cell: edge, tool, sensor, servo): normal force outside the shape change",
            "\"apply constant force 70 N in the orthogonal direction of the free movement\" (§4)",
            "|F - 70 N| <= 3 N outside the bump (ours)",
            format!("mean {:.2} N, |F - 70| <= {:.2} N", m.flat_mean, m.band_outside),
            judge_constant_force(Some(&f9)),
        ),
        Row::new(
            id,
            "normal force over the shape change (Fig. 9: t = 5-9 s; OUR 4 mm bump)",
            "\"between (t=5sec) and (t=9sec) shows the tracking of the sensor when change in the shape of workpiece occur\" (§4, Fig. 9)",
            "peak |F - 70| <= 10 N on the bump, within 3 N again 0.5 s after it (ours)",
            format!(
                "bump crossed {:.2}-{:.2} s; peak |F - 70| {:.2} N; within 3 N again {} after it",
                f9.change.0,
                f9.change.1,
                m.peak_inside,
                m.recovery.map_or("never".into(), |r| format!("{r:.2} s"))
            ),
            judge_tracks_change(Some(&f9)),
        ),
        Row::new(
            id,
            "chattering of the measured force on the flat (OUR sensor: 0.4 N noise, 0.5 N resolution, 3 % coupling)",
            "\"the signals are rather chattering. It was found that this is caused mainly by poor resolution, \
             cross-coupling and noise of the sensor\" (§4)",
            "std without the three < 1/sqrt(2) of the std with them (more than half the variance)",
            format!(
                "std {:.3} N with the sensor model, {clean_std:.3} N without noise, resolution, coupling",
                m.chatter_std
            ),
            judge_chatter(m.chatter_std, clean_std),
        ),
        Row::new(
            id,
            "CALIBRATE FS (line 9 of Fig. 8) out of contact: the same run without it",
            "\"The offset of the sensor and A/D converter, as well as the effect of gravity on the sensor and tool is \
             removed using command CALIBRATE FS\" (§3)",
            "true contact force on the flat within 1.5 N of 70 N (three resolution steps: ours)",
            format!(
                "true force {with_mean:.2} N; without line 9 {}",
                without_mean
                    .map_or("the run faults".into(), |m| format!("{m:.2} N (the loop holds the biased reading)"))
            ),
            judge_calibrated(Some(with_mean)),
        ),
        Row::new(
            id,
            "FSEL's sign: Fig. 8 with line 11 as FSEL 0 -1 0 0 2 3",
            "\"The value of the parameters s1 ..s6 selects the A/D channel where the corresponding force signal \
             appears. The negative parameter reverses the signal input sign\" (§3)",
            "as printed |F - 70| <= 3 N outside the bump; reversed not",
            rev.as_ref().map_or("reversed: the run faults or never crosses the bump".into(), |f| {
                format!("reversed: mean {:.2} N, |F - 70| up to {:.2} N", f.metrics.flat_mean, f.metrics.band_outside)
            }),
            judge_reversal(Some(&f9), rev.as_ref()),
        ),
    ])
}
