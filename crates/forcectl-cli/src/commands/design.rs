//! `forcectl design`: root-locus design of the force loop (Nemec & Zlajpah 1994 §2.1, Fig. 2).

use forcectl_sim::design::{C64, DiscreteTf, ForceLoop, ForcePath, MAX_LOOP_DELAY_SAMPLES, joint_loop_tf};
use forcectl_sim::identify::ModelFile;
use forcectl_sim::plant::{JointParams, TfPlant};

use super::sig;
use crate::error::CliError;
use crate::locus::{DesignSummary, locus, summarize};
use crate::output::{check_file, write_files};
use crate::plot::root_locus_svg;
use crate::{DesignArgs, FeedForwardArg, PlantArg};

/// Nemec & Zlajpah's sampling time, ns.
const PERIOD_NS: u64 = 10_000_000;

/// The identified model of `--model`.
fn read_model(path: &std::path::Path) -> Result<ModelFile, CliError> {
    let text = std::fs::read_to_string(path).map_err(CliError::io("read the model file", path))?;
    Ok(ModelFile::from_toml(&text)?)
}

/// The plant's `G(z)` and a one-line description of it.
pub(crate) fn plant_tf(args: &DesignArgs) -> Result<(DiscreteTf, String), CliError> {
    if let Some(path) = &args.model {
        let f = read_model(path)?;
        let m = f.model()?;
        return Ok((
            m.tf(),
            format!(
                "identified from {} (delay {}, na = {}, nb = {}, fit {:.1} %; force per command unit, K_se inside)",
                f.source.log,
                m.delay,
                m.a.len(),
                m.b.len(),
                m.validation_fit
            ),
        ));
    }
    let default_ms = match args.plant {
        PlantArg::Printed => 0.0,
        PlantArg::Joint => 20.0,
    };
    let ms = args.delay_ms.unwrap_or(default_ms);
    let ns = (ms * 1e6).round();
    let max_ms = (MAX_LOOP_DELAY_SAMPLES * PERIOD_NS) as f64 * 1e-6;
    if (ms * 1e6 - ns).abs() > 1e-3 || !(ns as u64).is_multiple_of(PERIOD_NS) || ms > max_ms {
        return Err(CliError::Usage(format!(
            "--delay-ms {ms}: the delay must be a multiple of the 10 ms sampling time, at most {max_ms} ms (0, 10, 20, …)"
        )));
    }
    let samples = ns as u64 / PERIOD_NS;
    match args.plant {
        PlantArg::Printed => {
            if args.feedforward.is_some() {
                return Err(CliError::Usage(
                    "--feedforward applies to the joint model: add --plant joint, or leave it out".into(),
                ));
            }
            let g = TfPlant::riko106().tf().delayed(samples as usize);
            let extra = if samples > 0 { format!(", + {ms} ms of delay") } else { String::new() };
            Ok((g, format!("Nemec & Zlajpah's printed G(z) (§2.1; T_s = 10 ms, one sample of delay inside{extra})")))
        }
        PlantArg::Joint => {
            let seed = JointParams::riko106();
            let (k_ff, what) = match args.feedforward.unwrap_or(FeedForwardArg::Ideal) {
                FeedForwardArg::Ideal => (seed.ideal_feedforward(), "K_t/n = 2.23 V s/rad"),
                FeedForwardArg::Table => (seed.k_ff, "the table's 15900"),
                FeedForwardArg::None => (0.0, "none"),
            };
            let path = ForcePath {
                antialias_pole: 50.0,
                period_ns: PERIOD_NS,
                delay_ns: samples * PERIOD_NS,
                contact_stiffness: args.kse,
            };
            let g = joint_loop_tf(&JointParams { k_ff, ..seed }, &path)?;
            Ok((
                g,
                format!(
                    "Nemec & Zlajpah's joint model (eq. 5-8; feed-forward {what}; a/(s+a), a = 50 rad/s; ZOH at 10 ms; {ms} ms loop delay)"
                ),
            ))
        }
    }
}

/// The margins as `design` and `identify` print them.
pub(crate) fn margins_text(m: &forcectl_sim::design::Margins) -> String {
    format!(
        "gain margin {} ({:.1} dB) at {:.1} rad/s, phase margin {}",
        sig(m.gain_margin, 4),
        20.0 * m.gain_margin.log10(),
        m.phase_crossover_rad_s,
        m.phase_margin_deg.map_or("none".to_string(), |p| format!("{p:.1} deg"))
    )
}

fn complex(z: C64) -> String {
    format!("{:.4}{:+.4}i", z.re, z.im)
}

/// The lines `design` prints.
pub(crate) fn report(args: &DesignArgs, what: &str, s: &DesignSummary) -> String {
    let line = |label: &str, value: String| format!("{label:<22}{value}\n");
    let pair = s.design_pair.map(|z| format!("  (dominant pair {} and its conjugate)", complex(z))).unwrap_or_default();
    [
        line("plant", what.to_string()),
        line(
            "K_se",
            if args.model.is_some() { "inside the identified model".into() } else { format!("{} N/rad", args.kse) },
        ),
        line("xi", format!("{}", args.xi)),
        line(
            "critical gain",
            format!(
                "K_f = {} rad/N  (a closed-loop pole reaches the unit circle at z = {})",
                sig(s.critical, 4),
                complex(s.critical_pole)
            ),
        ),
        line(&format!("gain for zeta = {}", s.zeta), format!("K_f = {} rad/N{pair}", sig(s.design, 4))),
        line("ratio", sig(s.ratio(), 4)),
        line(
            "Nemec & Zlajpah 1994 prints",
            "0.132 rad/N and 0.06 rad/N, ratio 2.2 (printed G(z), K_se = 350 N/rad, xi = 0.997)".into(),
        ),
    ]
    .concat()
}

/// Runs `forcectl design`.
pub(crate) fn run(args: &DesignArgs) -> Result<(), CliError> {
    let (g, what) = plant_tf(args)?;
    // The destinations are checked before anything is computed, printed or
    // written: a bad one leaves no file and no half of the output.
    for path in args.csv.iter().chain(&args.plot) {
        check_file(path)?;
    }
    // An identified model is force per command unit: the stiffness is inside.
    let k_se = if args.model.is_some() { 1.0 } else { args.kse };
    let lp = ForceLoop::new(g, k_se, args.xi)?;
    let s = summarize(&lp, args.zeta)?;
    // Compute everything before writing anything.
    let mut files: Vec<(&std::path::Path, Vec<u8>)> = Vec::new();
    if args.csv.is_some() || args.plot.is_some() {
        let l = locus(&lp, &s)?;
        if let Some(p) = &args.csv {
            files.push((p, l.to_csv().into_bytes()));
        }
        if let Some(p) = &args.plot {
            files.push((p, root_locus_svg(&l, &format!("Root locus, {}", short(args)), args.zeta)?.into_bytes()));
        }
    }
    let refs: Vec<(&std::path::Path, &[u8])> = files.iter().map(|(p, b)| (*p, b.as_slice())).collect();
    write_files(&refs)?;
    print!("{}", report(args, &what, &s));
    let m = lp.margins(s.design, &forcectl_sim::design::GainSearch::default())?;
    println!("{:<22}{}", "margins", margins_text(&m));
    if let Some(path) = &args.model {
        match read_model(path)?.k_se {
            Some(k) => println!("{:<22}{} = K_f K_se (K_se = {} from the log)", "K_0", sig(s.design * k, 4), sig(k, 4)),
            None => println!("{:<22}needs K_se, which the model file does not have", "K_0"),
        }
    }
    for (p, _) in &files {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// A short plot title.
fn short(args: &DesignArgs) -> String {
    if args.model.is_some() {
        return format!("identified model, xi = {}", args.xi);
    }
    let plant = match args.plant {
        PlantArg::Printed => "printed G(z)",
        PlantArg::Joint => "joint model",
    };
    format!("{plant}, K_se = {} N/rad, xi = {}", args.kse, args.xi)
}
