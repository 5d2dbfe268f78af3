//! Root-locus design of Nemec & Zlajpah's force loop (Nemec & Zlajpah 1994 §2.1, Fig. 2): the
//! closed-loop poles over 1000 gains, and the critical-gain search, on the
//! printed `G(z)` and on the joint model's force-loop plant.
//!
//! ```text
//! cargo bench --bench design
//! ```

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use forcectl_sim::design::{ForceLoop, GainSearch};
use forcectl_sim::plant::TfPlant;
use forcectl_sim::scenario::{NOMINAL_STIFFNESS, Riko106Plant, design_tf};

mod common;
use common::ThreadCpuTime;

/// `n` gains spaced logarithmically over `[lo, hi]`.
fn logspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let r = (hi / lo).ln();
    (0..n).map(|i| lo * (r * i as f64 / (n - 1) as f64).exp()).collect()
}

fn design(c: &mut Criterion<ThreadCpuTime>) {
    let printed = ForceLoop::new(TfPlant::riko106().tf(), NOMINAL_STIFFNESS, 0.997).unwrap();
    let joint_tf = design_tf(&Riko106Plant::Joint.step_plant(), NOMINAL_STIFFNESS).unwrap();
    let joint = ForceLoop::new(joint_tf, NOMINAL_STIFFNESS, 0.997).unwrap();
    let search = GainSearch::default();
    // Nemec & Zlajpah 1994 Fig. 2's range on the printed G(z): up to past the critical gain.
    let gains = logspace(1e-3, 1.0, 1000);
    let joint_gains = logspace(1e-5, 1e-2, 1000);
    for (name, lp, gains) in [("printed-G", &printed, &gains), ("joint", &joint, &joint_gains)] {
        let order = lp.characteristic(0.0).len() - 1;
        c.bench_function(&format!("design/root-locus-1000/{name}/order{order}"), |b| {
            b.iter(|| black_box(lp.root_locus(black_box(gains)).unwrap()))
        });
        c.bench_function(&format!("design/critical-gain/{name}/order{order}"), |b| {
            b.iter(|| black_box(lp.critical_gain(black_box(&search)).unwrap()))
        });
    }
}

criterion_group! {
    name = benches;
    config = common::long(30, 15);
    targets = design
}
criterion_main!(benches);
