use forcectl_sim::scenario::{
    GainMode, Seed1Plant, run_adaptive,
    stiffness::{Experiment, XI},
};
use std::hash::{Hash, Hasher};
#[test]
fn baseline() {
    let mut out = String::new();
    for plant in Seed1Plant::ALL {
        let ex = Experiment::new(plant, XI).unwrap();
        for mode in [GainMode::Fixed, GainMode::Adaptive] {
            for sc in [ex.rise_scenario(mode), ex.scenario(mode, 0.25, true)] {
                let r = run_adaptive(&sc).unwrap();
                let csv = r.trace.to_csv();
                let mut h = std::collections::hash_map::DefaultHasher::new();
                csv.hash(&mut h);
                format!("{:?}", r.loss_times_s).hash(&mut h);
                out += &format!("{} {} {:x} {}\n", plant.name(), mode.name(), h.finish(), r.max_force);
            }
        }
    }
    std::fs::write("/tmp/faults_baseline.txt", &out).unwrap();
    println!("{out}");
}
