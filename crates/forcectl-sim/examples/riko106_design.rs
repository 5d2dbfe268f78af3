//! Nemec & Zlajpah's root-locus design numbers (§2.1, Fig. 2): the critical gain and
//! the gain for a dominant damping ratio ζ = 0.5, for the printed reduced
//! `G(z)` and for the joint model of eq. 5–8 discretised with the anti-alias
//! filter and the 20 ms loop delay.
//!
//! `cargo run -p forcectl-sim --example riko106_design`

use forcectl_sim::design::{DesignError, DiscreteTf, ForceLoop, ForcePath, GainSearch, joint_loop_tf};
use forcectl_sim::plant::{JointParams, TfPlant};

const K_SE: f64 = 350.0;
const XI: f64 = 0.997;

fn row(name: &str, g: DiscreteTf, k_se: f64) -> Result<(), DesignError> {
    let lp = ForceLoop::new(g, k_se, XI)?;
    let s = GainSearch::default();
    let kc = lp.critical_gain(&s)?;
    let kz = lp.gain_for_damping(0.5, &s)?;
    println!("{name:<58} {kc:>12.4e} {kz:>12.4e} {:>7.3}", kc / kz);
    Ok(())
}

fn main() -> Result<(), DesignError> {
    println!("{:<58} {:>12} {:>12} {:>7}", "plant (K_se = 350 N/rad, xi = 0.997)", "K_f crit", "K_f zeta=.5", "ratio");
    let printed = TfPlant::riko106().tf();
    println!("printed G(z): DC gain {:.5}", printed.dc_gain());
    row("printed G(z)", printed.clone(), K_SE)?;
    let k_se_paper = K_SE * ForceLoop::new(printed.clone(), K_SE, XI)?.critical_gain(&GainSearch::default())? / 0.132;
    row(&format!("printed G(z), K_se = {k_se_paper:.1} N/rad"), printed.clone(), k_se_paper)?;
    row("printed G(z) z^-1", printed.delayed(1), K_SE)?;
    let seed = JointParams::riko106();
    for (name, k_ff) in
        [("table's 15900", seed.k_ff), ("ideal K_t/n", seed.ideal_feedforward()), ("no feed-forward", 0.0)]
    {
        let g = joint_loop_tf(&JointParams { k_ff, ..seed }, &ForcePath::riko106())?;
        row(&format!("joint model, K_ff {name}, a/(s+a), 20 ms"), g, K_SE)?;
    }
    Ok(())
}
