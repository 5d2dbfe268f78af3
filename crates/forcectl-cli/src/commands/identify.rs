//! `forcectl identify`: the force loop's plant from a logged run (an ARX
//! model from the command to the force, `forcectl_sim::identify`), the
//! design on it, a model file and a plot of measured against predicted
//! force. With `--simulate`, the run is first made in the simulator: the
//! identification experiment of `forcectl_sim::scenario::excite` on a plant
//! of Nemec & Zlajpah 1994, logged to MCAP.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use forcectl_log::{
    Axes, ControllerSample, Event, ForceSample, JointSample, LogReader, LogWriter, LoopSeries,
    series::{EXCITATION_END_PHASE, EXCITATION_PHASE},
};
use forcectl_sim::design::GainSearch;
use forcectl_sim::identify::{ArxSearch, Identification, Method, ModelFile, ModelSource, contact_stiffness, identify};
use forcectl_sim::scenario::excite::{Excitation, Prbs, run_excitation};

use super::sig;
use crate::error::CliError;
use crate::locus::summarize;
use crate::output::{check_file, write_files};
use crate::plot::{FIXED, Panel, REFERENCE, Series, time_series_svg};
use crate::{IdentifyArgs, SimulateArg};

/// The experiment of `--simulate`.
fn experiment(args: &IdentifyArgs, plant: SimulateArg) -> Excitation {
    let mut ex = match plant {
        SimulateArg::Printed => Excitation::printed(args.seed),
        SimulateArg::Joint => Excitation::joint(args.seed),
    };
    if let Some(a) = args.amplitude {
        ex.amplitude = a;
    }
    if let Some(f) = args.force {
        ex.scenario.force_ref = f;
    }
    if let Some(s) = args.duration {
        // One bit per period: the shortest PRBS order whose period covers it.
        let bits = (s * 1e9 / ex.period_ns() as f64).ceil().max(1.0) as u64;
        ex.prbs_order = Prbs::covering(bits);
        ex.scenario.duration_ns = ex.start_ns + (s * 1e9).round() as u64;
    }
    ex
}

/// Runs the experiment and writes its log.
fn simulate(args: &IdentifyArgs, plant: SimulateArg) -> Result<String, CliError> {
    let ex = experiment(args, plant);
    let run = run_excitation(&ex)?;
    let tr = &run.result.trace;
    let col = |name| tr.column(name).unwrap_or_default();
    let (t, fr, f, u, q) = (col("time_s"), col("force_ref_n"), col("force_n"), col("command_rad"), col("position_rad"));
    let mut log = LogWriter::create(&args.log)?;
    let one = |v: f64| Axes::from_iter([v]);
    let name = match plant {
        SimulateArg::Printed => "the printed G(z) of Nemec & Zlajpah 1994",
        SimulateArg::Joint => "the joint of Nemec & Zlajpah 1994 under the split timing",
    };
    let meta = BTreeMap::from([
        ("plant".to_string(), name.to_string()),
        ("stiffness_n_per_rad".to_string(), ex.scenario.stiffness.to_string()),
        ("gain_rad_per_n".to_string(), ex.scenario.gain.to_string()),
        ("xi".to_string(), ex.scenario.xi.to_string()),
        ("force_ref_n".to_string(), ex.scenario.force_ref.to_string()),
        ("prbs_amplitude_rad".to_string(), ex.amplitude.to_string()),
        ("prbs_order".to_string(), ex.prbs_order.to_string()),
        ("sensor_noise_n".to_string(), ex.sensor.noise_std[2].to_string()),
    ]);
    log.write_metadata("identification", &meta)?;
    log.write_event(0, &Event::phase("contact"))?;
    let mut marks =
        [(run.window_ns.0, EXCITATION_PHASE), (run.window_ns.1, EXCITATION_END_PHASE)].into_iter().peekable();
    for k in 0..t.len() {
        let ns = (t[k] * 1e9).round() as u64;
        while let Some(&(at, phase)) = marks.peek() {
            if at > ns {
                break;
            }
            log.write_event(at, &Event::phase(phase))?;
            marks.next();
        }
        let force =
            ForceSample { measured: one(f[k]), reference: one(fr[k]), conditioned: one(f[k]), sensor_fault: false };
        log.write_force(ns, &force)?;
        let ctrl = ControllerSample {
            u: one(u[k]),
            force_error: one(fr[k] - f[k]),
            k_f: one(ex.scenario.gain),
            lambda: 1.0,
            ..Default::default()
        };
        log.write_controller(ns, &ctrl)?;
        log.write_joints(ns, &JointSample { q: one(q[k]), q_d: one(u[k]), ..Default::default() })?;
    }
    for (at, phase) in marks {
        log.write_event(at, &Event::phase(phase))?;
    }
    log.finish()?;
    Ok(format!(
        "simulated {name} at {} N/rad: {} N held at K_f = {} rad/N, PRBS of ±{} rad from {:.2} s to {:.2} s, \
         sensor noise {} N; wrote {}\n",
        ex.scenario.stiffness,
        ex.scenario.force_ref,
        ex.scenario.gain,
        ex.amplitude,
        run.window_ns.0 as f64 * 1e-9,
        run.window_ns.1 as f64 * 1e-9,
        ex.sensor.noise_std[2],
        args.log.display()
    ))
}

/// The contact stiffness: from the logged position when there is one (a
/// single-joint loop), else the stiffness estimator's mean, else none.
fn stiffness(s: &LoopSeries, id: &Identification) -> Option<(f64, &'static str)> {
    let (lo, hi) = id.range;
    if !s.position.is_empty()
        && let Some(k) = contact_stiffness(&s.position[lo..hi], &s.force[lo..hi])
        && k > 0.0
    {
        return Some((k, "slope of the force over /joints q"));
    }
    let est: Vec<f64> = s.k_se[lo..hi].iter().copied().filter(|k| k.is_finite() && *k > 0.0).collect();
    (!est.is_empty()).then(|| (est.iter().sum::<f64>() / est.len() as f64, "mean of /controller k_se"))
}

/// Runs `forcectl identify`.
pub(crate) fn run(args: &IdentifyArgs) -> Result<(), CliError> {
    for path in args.model.iter().chain(&args.plot) {
        check_file(path)?;
    }
    let mut out = String::new();
    if let Some(plant) = args.simulate {
        out.push_str(&simulate(args, plant)?);
    }
    let log = LogReader::open(&args.log).map_err(CliError::ReadLog)?;
    let s = log.loop_series(args.axis)?;
    let method = if args.arx { Method::Arx } else { Method::OutputError };
    let search = ArxSearch {
        max_na: args.max_order as usize,
        max_nb: args.max_order as usize,
        max_delay: args.max_delay as usize,
        contact_force: args.contact_force,
        method,
        ..ArxSearch::default()
    };
    let id = identify(&s.command, &s.force, s.period_ns, &search)?;
    let m = &id.model;
    let k_se = stiffness(&s, &id);
    let lp = m.force_loop(args.xi)?;
    let summary = summarize(&lp, args.zeta)?;
    let margins = lp.margins(summary.design, &GainSearch::default())?;
    let source = ModelSource {
        log: args.log.display().to_string(),
        axis: s.axis,
        command: format!("/controller u[{}]", s.axis),
        force: format!("/force {}[{}]", s.force_field.name(), s.axis),
        start_ns: s.time_ns[id.range.0],
        samples: id.range.1 - id.range.0,
    };
    let file = ModelFile::new(m, method, k_se.map(|k| k.0), source.clone());
    let mut files: Vec<(&std::path::Path, Vec<u8>)> = Vec::new();
    if let Some(p) = &args.model {
        files.push((p, file.to_toml().into_bytes()));
    }
    if let Some(p) = &args.plot {
        let v = id.validation_start;
        let sim = m.simulate(&s.command[id.range.0..id.range.1], &s.force[id.range.0..id.range.1], v - id.range.0);
        let t0 = s.time_ns[0] as f64 * 1e-9;
        let times: Vec<f64> = s.time_ns[v..id.range.1].iter().map(|&t| t as f64 * 1e-9 - t0).collect();
        let measured = times.iter().copied().zip(s.force[v..id.range.1].iter().copied()).collect();
        let predicted = times.iter().copied().zip(sim.iter().copied()).collect();
        let panel = Panel {
            y_label: "force (N)".into(),
            series: vec![
                Series { name: "measured".into(), colour: REFERENCE, points: measured },
                Series { name: format!("model, fit {:.1} %", m.validation_fit), colour: FIXED, points: predicted },
            ],
            marks: Vec::new(),
            y_range: None,
        };
        let title = format!("Held-out part of {}: measured vs predicted force", source.log);
        files.push((p, time_series_svg(&title, &[panel])?.into_bytes()));
    }
    let refs: Vec<(&std::path::Path, &[u8])> = files.iter().map(|(p, b)| (*p, b.as_slice())).collect();
    write_files(&refs)?;
    out.push_str(&report(args, &s, &id, k_se, &summary, &margins));
    for (p, _) in &files {
        let _ = writeln!(out, "wrote {}", p.display());
    }
    print!("{out}");
    Ok(())
}

fn report(
    args: &IdentifyArgs,
    s: &LoopSeries,
    id: &Identification,
    k_se: Option<(f64, &str)>,
    d: &crate::locus::DesignSummary,
    margins: &forcectl_sim::design::Margins,
) -> String {
    let m = &id.model;
    let mut o = String::new();
    let line = |o: &mut String, label: &str, value: String| {
        let _ = writeln!(o, "{label:<22}{value}");
    };
    let t = s.period_ns as f64 * 1e-9;
    line(
        &mut o,
        "data",
        format!(
            "{}: /controller u[{a}] -> /force {}[{a}], {} samples at {} ms ({:.2} s{})",
            args.log.display(),
            s.force_field.name(),
            id.range.1 - id.range.0,
            t * 1e3,
            (id.range.1 - id.range.0) as f64 * t,
            if s.from_events { ", the excitation window" } else { "" },
            a = s.axis
        ),
    );
    line(
        &mut o,
        "model",
        format!(
            "A(z^-1) y = z^-{} B(z^-1) u + c, na = {}, nb = {} ({}; AIC on the held-out {} samples)",
            m.delay,
            m.a.len(),
            m.b.len(),
            if args.arx { "ARX least squares" } else { "output error, Steiglitz-McBride" },
            m.validation_rows
        ),
    );
    line(&mut o, "delay", format!("{} samples ({} ms)", m.delay, m.delay as f64 * t * 1e3));
    let theta = m.theta();
    let ci = m.confidence_intervals();
    let names: Vec<String> = (1..=m.a.len())
        .map(|i| format!("a{i}"))
        .chain((0..m.b.len()).map(|j| format!("b{j}")))
        .chain(std::iter::once("c".to_string()))
        .collect();
    for ((name, v), (lo, hi)) in names.iter().zip(&theta).zip(&ci) {
        line(&mut o, &format!("  {name}"), format!("{}  (95 %: {} .. {})", sig(*v, 5), sig(*lo, 4), sig(*hi, 4)));
    }
    let poles = m.poles().unwrap_or_default();
    let list = |z: &[forcectl_sim::design::C64]| {
        z.iter().map(|z| format!("{:.4}{:+.4}i", z.re, z.im)).collect::<Vec<_>>().join(", ")
    };
    line(&mut o, "poles", list(&poles));
    line(&mut o, "zeros", list(&forcectl_sim::design::roots(&m.b).unwrap_or_default()));
    line(&mut o, "DC gain", format!("{} N per command unit", sig(m.tf().dc_gain(), 4)));
    line(
        &mut o,
        "validation",
        format!(
            "simulation fit {:.1} % of the held-out force, one-step residual {} N rms, noise {} N",
            m.validation_fit,
            sig(m.validation_rms, 3),
            sig(m.noise_variance.sqrt(), 3)
        ),
    );
    line(&mut o, "critical gain", format!("K_f = {} (command units per N)", sig(d.critical, 4)));
    line(&mut o, &format!("gain for zeta = {}", d.zeta), format!("K_f = {} (xi = {})", sig(d.design, 4), args.xi));
    line(&mut o, "margins", super::design::margins_text(margins));
    match k_se {
        Some((k, how)) => {
            line(&mut o, "K_se", format!("{} N per command unit ({how})", sig(k, 4)));
            line(&mut o, "K_0", format!("{} = K_f K_se, the adaptive law's reference loop gain", sig(d.design * k, 4)));
        }
        None => line(
            &mut o,
            "K_0",
            "needs K_se: log /joints q of a single joint or the stiffness estimator's /controller k_se".into(),
        ),
    }
    o
}
