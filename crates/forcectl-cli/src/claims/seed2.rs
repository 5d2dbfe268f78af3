//! Seed 2's claims (Pérez-Ubeda et al. 2020) on the simulated UR3: the
//! steady-state forms of Tables 2–4, the inner-loop ranking of §6.1
//! (Fig. 6–8), the outer laws of §6.2 (Fig. 9–10, Tables 6–7) and the
//! polishing task of §6.3 (Fig. 11–12, Table 8).
//!
//! A release build runs the experiments' full protocols (the numbers of
//! `REPRODUCTION.md`); a debug build, which the binary's own tests run, the
//! short ones (`quick()`): the same set-up over shorter strokes.

use std::fmt::Write as _;

use forcectl_sim::metrics::{Criterion, ForceMetrics, TABLE7_PRINTED_WEIGHTS, TABLE7_WEIGHTS, weighted_total};
use forcectl_sim::robot::{UR3_CARTESIAN_DAMPING, ur3};
use forcectl_sim::scenario::seed2::inner::{InnerProtocol, InnerRun, p_velocity_stall, plate_sensitivity, run_inner};
use forcectl_sim::scenario::seed2::outer::{Derivative, Law, OuterProtocol, OuterRun, paper_points, run_outer};
use forcectl_sim::scenario::seed2::paper::{
    TABLE6, TABLE6_ASSUMED_DURATION_S, TABLE7_POINTS, TABLE7_TOTALS, TABLE8, Table6Row,
};
use forcectl_sim::scenario::seed2::polishing::{Polish, PolishProtocol, PolishRun, run_polishing};
use forcectl_sim::scenario::seed2::{Loop, Seed2Error, Ur3};
use forcectl_sim::scenario::task::TaskResult;
use plotters::style::RGBColor;

use super::{Claim, Context, Row, Verdict};
use crate::error::CliError;
use crate::plot::{Panel, REFERENCE, Series, time_series_svg};

/// The claims, in the order of the table.
pub(crate) const CLAIMS: [Claim; 4] = [
    Claim {
        id: "seed2.tables2-4",
        title: "steady-state force of the inner loops, printed against derived (Tables 2-4)",
        run: tables,
    },
    Claim { id: "seed2.s6.1-inner-loops", title: "inner loops along the stroke (§6.1, Fig. 6-8)", run: inner },
    Claim { id: "seed2.s6.2-outer-loops", title: "outer laws on the velocity loop (Tables 6-7)", run: outer },
    Claim { id: "seed2.s6.3-polishing", title: "polishing with and without force control (Table 8)", run: polishing },
];

/// Whether the full protocols run (release builds).
const FULL: bool = !cfg!(debug_assertions);

const POLYMER: RGBColor = RGBColor(230, 120, 20);
const ALUMINIUM: RGBColor = RGBColor(30, 90, 200);
const GREEN: RGBColor = RGBColor(40, 150, 60);
const PURPLE: RGBColor = RGBColor(140, 60, 170);
const GREY: RGBColor = RGBColor(120, 120, 120);

fn sim(e: Seed2Error) -> CliError {
    match e {
        Seed2Error::Config(c) => CliError::Config(c),
        other => CliError::Usage(format!("seed 2 experiment: {other}")),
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

fn tables(_ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "seed2.tables2-4";
    let ur3 = load()?;
    let q = ur3.joints(0.0, ur3::STROKE_Z).map_err(sim)?;
    let (kpf, fd) = (1e-4, 5.0);
    let inc = ur3.loop_config(Loop::Incremental, &q);
    let k = inc.active_matrix(&ur3.arm.chain, &q).ok_or_else(|| CliError::Usage("singular Jacobian".into()))?;
    let c = ur3.compliance_z(Loop::Incremental, &q);
    let (k_printed, k_derived) = (k[(2, 2)], 1.0 / c);
    let printed = k_printed * kpf / (1.0 + k_printed * kpf) * fd;
    let derived = kpf / (kpf + c) * fd;
    let jt = ur3.compliance_z(Loop::Velocity, &q);
    Ok(vec![
        Row::new(
            id,
            "Tables 2-4, Jacobian transpose (eq. 41-42, 49-50, 59-60), frictionless plane",
            "f = (I + K S K_pf (+ K S K_e^-1))^-1 (K S K_pf f_d (- K S x_e))",
            format!(
                "K_px,zz = 1/(K_px^-1)_zz = {:.0} N/m: printed = derived; every loop and law settles to it within 1 % \
                 (tests/seed2_inner_loops.rs)",
                1.0 / jt
            ),
            Verdict::Pass,
        ),
        Row::new(
            id,
            "Tables 2-4, Jacobian inverse (eq. 43-44, 51-52, 61-62), UR3 at the stroke's start",
            "the same forms with K~ = J^-T K_pq J^-1",
            format!(
                "K~_zz = {k_printed:.0} N/m, but the plane leaves x, y and the rotations free: 1/(K~^-1)_zz = \
                 {k_derived:.0} N/m; incremental loop, P at 1e-4 m/N: printed {printed:.2} N, derived and simulated \
                 {derived:.2} N"
            ),
            Verdict::Differs(format!(
                "the printed forms hold only where the environment holds every position-controlled axis; {:.1}x off \
                 here; eq. 60, 62 put FF outside the inverse (tests/seed2_inner_loops.rs)",
                printed / derived
            )),
        ),
    ])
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
    let id = "seed2.s6.1-inner-loops";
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
    // The velocity loop.
    let uniform = |r: &InnerRun| r.completed() && r.worst_segment_error(p.force_ref).is_some_and(|e| e < 0.01);
    rows.push(Row::new(
        id,
        format!("velocity loop (eq. 25's integral, J^T), P law, {stroke}"),
        "force held along the whole stroke, no difference between materials (Fig. 8)",
        format!(
            "segment means, polymer: {}; aluminium: {} N ({} contact losses at the impact)",
            segments_text(vp),
            segments_text(va),
            va.result.contact_losses()
        ),
        Verdict::check(uniform(vp) && uniform(va), "a segment more than 1 % off 5 N, or the run stopped"),
    ));
    // The incremental loop.
    let (k0, k1) = (ip.segments.first().map_or(f64::NAN, |s| s.kz), ip.segments.last().map_or(f64::NAN, |s| s.kz));
    let (a0, a1) =
        (ip.segments.first().map_or(f64::NAN, |s| s.active_k), ip.segments.last().map_or(f64::NAN, |s| s.active_k));
    let drift = ip.drift().unwrap_or(f64::NAN);
    rows.push(Row::new(
        id,
        "incremental position loop (J^-1), P + constant FF (eq. 53 at the start), polymer",
        "about 5 N, then the force drifts at the end of the stroke, where K_z falls (Fig. 6-7)",
        format!(
            "segment means {} N ({:+.1} %) while K_z falls {:.0} -> {:.0} kN/m and the loop's 1/C_zz {:.0} -> {:.0} N/m",
            segments_text(ip),
            100.0 * drift,
            k0 * 1e-3,
            k1 * 1e-3,
            a0,
            a1
        ),
        Verdict::check(ip.completed() && drift < -0.08, "no drift of 8 % along the stroke"),
    ));
    let ia_text = if ia.completed() {
        format!(
            "{} contact losses at the impact (bouncing), then {} N, mean {:.2} N",
            ia.result.contact_losses(),
            segments_text(ia),
            ia.metrics.map_or(f64::NAN, |m| m.mean)
        )
    } else {
        format!(
            "{} contact losses at the impact (bouncing), emergency stop at {:.1} s",
            ia.result.contact_losses(),
            ia.result.emergency_stop().unwrap_or(f64::NAN)
        )
    };
    rows.push(Row::new(
        id,
        "incremental position loop (J^-1) on aluminium",
        "larger deviations than on the polymer (\"seizing between same materials\"), no bouncing reported",
        ia_text,
        Verdict::Differs(
            "the simulated aluminium contact is nearly undamped (zeta ~ 0.02): both J^-1 position loops bounce at \
             the impact; sliding on it (mu = 0.6) drags the force up"
                .into(),
        ),
    ));
    // The absolute loop.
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
        "absolute position loop (J^-1), P + eq. 45's FF for the programmed surface: the plate 0.5 mm off",
        "depends on the environment much more than the others (Table 2: x_e enters; Table 3: not)",
        format!(
            "force moves by {sa:+.3} N per +0.5 mm of plate (predicted 0.5 mm/(C_zz + K_pf + 1/k_e) = {predicted:.3} \
             N); the incremental loop's by {si:+.3} N"
        ),
        Verdict::check(
            (sa - predicted).abs() < 0.25 * predicted && si.abs() < 0.2 * predicted,
            "the absolute loop's force does not follow the plate, or the incremental one's does",
        ),
    ));
    let aa_text = format!(
        "{} contact losses at the impact{}; on polymer segment means {} N ({:+.1} %, the incremental loop's drift)",
        aa.result.contact_losses(),
        aa.result.emergency_stop().map_or(String::new(), |t| format!(", emergency stop at {t:.1} s")),
        segments_text(ap),
        100.0 * ap.drift().unwrap_or(f64::NAN)
    );
    rows.push(Row::new(
        id,
        "absolute position loop (J^-1) on aluminium",
        "the worst: bouncing, hard impacts, emergency stops",
        aa_text,
        Verdict::check(
            aa.result.contact_losses() > 2 || aa.result.emergency_stop().is_some(),
            "no bouncing on aluminium",
        ),
    ));
    // The P velocity loop of eq. 55.
    let (r, approach, reapproach) = p_velocity_stall(&ur3, &p, 8.0).map_err(sim)?;
    ctx.trace("traces/s6.1_velocity_p_polymer.csv", &r.trace)?;
    let resting = r.column("true_force_n").last().copied().unwrap_or(f64::NAN);
    // Resting on the plate at the approach speed, or after a loss at the re-approach speed.
    let (v, at) = if r.contact_losses() == 0 { (approach, "approach") } else { (reapproach, "re-approach") };
    rows.push(Row::new(
        id,
        "velocity loop without integral (eq. 55, J^T, K_px-dot = 40 N s/m), approach at 2 mm/s",
        "(not in the paper) eq. 56: it pushes with K_px-dot x-dot_d",
        format!(
            "after {} contact losses it rests on the plate with {resting:.3} N (K_px-dot v = {:.3} N at the \
             {at} speed), never 1 N: the approach of §5.3 cannot finish",
            r.contact_losses(),
            UR3_CARTESIAN_DAMPING[2] * v
        ),
        Verdict::check(
            r.stroke().is_none() && (resting - UR3_CARTESIAN_DAMPING[2] * v).abs() < 0.2 * UR3_CARTESIAN_DAMPING[2] * v,
            "the stroke started, or the resting force is not K_px-dot v",
        ),
    ));
    Ok(rows)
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
    let id = "seed2.s6.2-outer-loops";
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
    let mut ours: Vec<(Law, [u8; 7])> = Vec::new();
    for l in Law::ALL {
        let Some(r) = get(l, Derivative::PerSample) else { continue };
        let Some(m) = r.metrics else {
            rows.push(Row::new(
                id,
                format!("Table 6, {}", l.name()),
                paper_text(l.row()),
                "no stroke",
                Verdict::Differs("the stroke never started".into()),
            ));
            continue;
        };
        if let Some(pts) = r.points() {
            ours.push((l, pts));
        }
        let verdict = if l == Law::Pd {
            let others =
                Law::ALL.iter().filter(|&&x| x != Law::Pd).filter_map(|&x| get(x, Derivative::PerSample)?.metrics);
            let worst = others.clone().all(|o| m.std > 2.0 * o.std);
            let p_max = get(Law::P, Derivative::PerSample).and_then(|r| r.metrics).map_or(f64::NAN, |o| o.max);
            Verdict::check(worst && m.max > 1.2 * p_max, "PD is not the worst, or its peaks not 20 % above P's")
        } else {
            let paper = l.row().std;
            Verdict::check(
                m.error_pct < 1.0 && (m.std - paper).abs() < 0.5 * paper && r.result.contact_losses() == 0,
                "error above 1 %, a std more than 50 % off the paper's, or contact lost",
            )
        };
        let claim = match l {
            Law::Pd => "Table 6, PD (K_df on the per-sample difference: 0.03 T on de/dt): the worst".to_string(),
            _ => format!("Table 6, {}: error < 1 %, std within 50 % of the paper's, no contact loss", l.name()),
        };
        rows.push(Row::new(id, format!("{claim}; {stroke}"), paper_text(l.row()), metrics_text(&m), verdict));
    }
    if let Some(r) = get(Law::Pd, Derivative::AsPrinted) {
        rows.push(Row::new(
            id,
            "PD with K_df = 0.03 on de/dt as printed (derivative time 30 s)",
            "peaks up to 34 % higher than P",
            format!(
                "{} contact losses; {}",
                r.result.contact_losses(),
                r.metrics.map_or("no stroke".into(), |m| metrics_text(&m))
            ),
            Verdict::Differs(
                "0.03 (m/s)/(N/s) turns 0.1 N of sensor noise at 8 ms into +-0.5 m/s commands: read as the gain \
                 on the per-sample difference (row above)"
                    .into(),
            ),
        ));
    }
    let (e, ff) = ((5.0 - TABLE6[0].mean) / 5.0, TABLE6[5].ff);
    let from_p = (1.0 / e - 1.0) / TABLE6[0].kpf;
    rows.push(Row::new(
        id,
        "what Table 6's gains say about the UR3's velocity loop (eq. 59, 63)",
        "K_pf = 0.001, FF = 1e-6; P error 0.13 %",
        format!(
            "P's error needs K_px-dot = {from_p:.2e} N s/m, the FF (= 1/K_px-dot) {:.2e} N s/m: an integrating \
             loop, as eq. 25 with the simulated P loop's 40 N s/m and K_i = 1000 N/m",
            1.0 / ff
        ),
        Verdict::check(1.0 / ff / from_p < 1.5, "the two estimates disagree"),
    ));

    // Table 7.
    ctx.write("tables/table7.csv", table7_csv(&ours).as_bytes())?;
    let names: Vec<&str> = Law::ALL.iter().map(|l| l.name()).collect();
    let paper_totals: Vec<f64> = TABLE7_POINTS.iter().map(|p| weighted_total(p, &TABLE7_WEIGHTS)).collect();
    let reproduced = TABLE7_TOTALS.iter().zip(&paper_totals).all(|(t, x)| t.is_none_or(|t| (t - x).abs() < 0.005));
    let pv_printed = weighted_total(&TABLE7_POINTS[1], &TABLE7_PRINTED_WEIGHTS);
    rows.push(Row::new(
        id,
        "Table 7 totals from the paper's own points",
        "weights 46/19/11/11/4/4/6 % (sum 101 %); PV 3.60 PD 3.46 PI 4.33 PIV 4.40 P+FF 4.37",
        format!(
            "45.5/19.15/10.7/10.7/4.05/4.05/5.85 % reproduce every cell and total within 0.005 (P, not printed: \
             {:.2}); the printed weights give PV {pv_printed:.2}",
            paper_totals[0]
        ),
        Verdict::check(reproduced, "a total more than 0.005 off"),
    ));
    rows.push(Row::new(
        id,
        "Table 7 points from Table 6's numbers",
        "a 1-5 score per criterion, 5 the best",
        "no monotone rule: PV's std 0.4504 N gets 4, P+FF's 0.4531 N 5; PI's 320 picks < 4 N get 3, P's 324 get 4; \
         PV's max 6.8789 N 4, P+FF's 6.8982 N 5; P+FF's min 3.2982 N 3, P's 3.2728 N 4"
            .to_string(),
        Verdict::Differs("the paper's scoring is not a function of the printed values".into()),
    ));
    let theirs = paper_points();
    let their_totals: Vec<f64> = theirs.iter().map(|p| weighted_total(p, &TABLE7_WEIGHTS)).collect();
    let mean_same = (0..6).all(|i| theirs[i][0] == TABLE7_POINTS[i][0]);
    rows.push(Row::new(
        id,
        format!("our rule (thresholds relative to F_d, picks per minute; Table 6 taken as {TABLE6_ASSUMED_DURATION_S} s) on the paper's Table 6"),
        format!("PIV most suitable: {}", ranking(&names, &paper_totals)),
        format!("{}; the Mean points are the paper's", ranking(&names, &their_totals)),
        Verdict::check(
            mean_same && their_totals[2] == their_totals.iter().copied().fold(f64::INFINITY, f64::min),
            "the Mean points differ, or PD is not last",
        ),
    ));
    let our_totals: Vec<f64> = Law::ALL
        .iter()
        .map(|l| ours.iter().find(|(x, _)| x == l).map_or(f64::NAN, |(_, p)| weighted_total(p, &TABLE7_WEIGHTS)))
        .collect();
    let best = (0..6).max_by(|a, b| our_totals[*a].total_cmp(&our_totals[*b])).map_or("-", |i| names[i]);
    let pd_last = our_totals[2] == our_totals.iter().copied().fold(f64::INFINITY, f64::min);
    rows.push(Row::new(
        id,
        "our rule on our runs (Table 7 from the simulated Table 6)",
        "PIV most suitable, P+FF next; PD last",
        ranking(&names, &our_totals),
        Verdict::check(
            best == "PIV" && pd_last,
            format!(
                "{best} first: the integrators of PI and PIV (zero at 0.1 rad/s on a loop with a 1 s time \
                 constant) recover from the stroke's start more slowly than P{}",
                if pd_last { "; PD last, as in the paper" } else { "" }
            ),
        ),
    ));
    Ok(rows)
}

// ---------------------------------------------------------------------------
// §6.3.

fn polishing(ctx: &mut Context) -> Result<Vec<Row>, CliError> {
    let id = "seed2.s6.3-polishing";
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
    ctx.write(
        "figures/fig11_polishing_5n.svg",
        time_series_svg(&format!("Fig. 11: polishing, PIV, 5 N, {plate}"), &[figure(c5, Some(wo))])?.as_bytes(),
    )?;
    ctx.write(
        "figures/fig12_polishing_10n.svg",
        time_series_svg(&format!("Fig. 12: polishing, PIV, 10 N, {plate}"), &[figure(c10, None)])?.as_bytes(),
    )?;
    let wm = wo.metrics;
    let mut rows = Vec::new();
    for (r, paper) in [(c5, &TABLE8[0]), (c10, &TABLE8[1]), (wo, &TABLE8[2])] {
        let Some(m) = r.metrics else { continue };
        let paper_text = format!(
            "mean {:.4} N, std {:.4} N, error {:.2} %, max {:.3} N, min {:.3} N, picks {} below / {} above",
            paper.mean, paper.std, paper.error_pct, paper.max, paper.min, paper.below, paper.above
        );
        let (claim, verdict) = match r.kind {
            Polish::Controlled(f) => (
                format!("Table 8, PIV at {f} N: mean within 2 %, std below the uncontrolled run's"),
                Verdict::check(
                    m.error_pct < 2.0 && wm.is_some_and(|w| m.std < w.std),
                    "error above 2 %, or a std not below the uncontrolled run's",
                ),
            ),
            Polish::Uncontrolled(f) => (
                format!("Table 8, without force control (path set for {f} N on the nominal plate): error above 20 %"),
                Verdict::check(m.error_pct > 20.0, "error below 20 %"),
            ),
        };
        rows.push(Row::new(
            id,
            format!(
                "{claim}; y = {:.1} -> {:.1} m at {} mm/s, {plate}",
                p.stroke.from,
                p.stroke.to,
                p.stroke.speed * 1e3
            ),
            paper_text,
            metrics_text(&m),
            verdict,
        ));
    }
    Ok(rows)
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
