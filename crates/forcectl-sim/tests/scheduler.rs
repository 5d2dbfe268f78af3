//! Scheduler: exact counts and times over 10 h, the order inside an
//! instant, validation.

use forcectl::Rule;
use forcectl_sim::scheduler::{Scheduler, SchedulerConfig};

#[test]
fn ten_hours_of_ticks_are_exact() {
    const END: u64 = 10 * 3600 * 1_000_000_000;
    let cfg = SchedulerConfig::riko106();
    let (mut main, mut axis, mut both, mut plant) = (0u64, 0u64, 0u64, 0u64);
    let (mut last_main, mut last_axis) = (None, None);
    let mut prev = None;
    for t in Scheduler::new(cfg).unwrap().take_while(|t| t.time_ns < END) {
        if let Some(p) = prev {
            assert!(t.time_ns > p);
        }
        prev = Some(t.time_ns);
        assert!(t.main || t.axis);
        if t.main {
            assert_eq!(t.time_ns % 10_000_000, 0);
            main += 1;
            last_main = Some(t.time_ns);
        }
        if t.axis {
            assert_eq!(t.time_ns % 1_600_000, 0);
            axis += 1;
            last_axis = Some(t.time_ns);
        }
        if t.main && t.axis {
            assert_eq!(t.time_ns % 40_000_000, 0);
            both += 1;
        }
        plant += t.plant_steps;
    }
    assert_eq!(main, 3_600_000);
    assert_eq!(axis, 22_500_000);
    assert_eq!(both, 900_000);
    assert_eq!(plant, 360_000_000);
    assert_eq!(last_main, Some(END - 10_000_000));
    assert_eq!(last_axis, Some(END - 1_600_000));
}

#[test]
fn ticks_over_one_common_period_in_order() {
    // Over 80 ms (twice the common period of 1.6 ms and 10 ms, 40 ms): 51 axis ticks
    // (0 … 80 ms), 9 main ticks, three shared instants (0, 40 and 80 ms).
    let ticks: Vec<_> =
        Scheduler::new(SchedulerConfig::riko106()).unwrap().take_while(|t| t.time_ns <= 80_000_000).collect();
    assert_eq!(ticks.iter().filter(|t| t.axis).count(), 51);
    assert_eq!(ticks.iter().filter(|t| t.main).count(), 9);
    let times: Vec<u64> = ticks.iter().map(|t| t.time_ns / 100_000).take(10).collect();
    // In units of 100 µs: axis every 16, main every 100.
    assert_eq!(times, [0, 16, 32, 48, 64, 80, 96, 100, 112, 128]);
    // Plant steps fill the gaps exactly: 96 → 100 is 4 steps, 100 → 112 is 12.
    assert_eq!(ticks[6].plant_steps, 4);
    assert!(ticks[7].main && !ticks[7].axis && ticks[7].plant_steps == 12);
    assert!(ticks[0].main && ticks[0].axis);
    assert_eq!(
        ticks.iter().filter(|t| t.main && t.axis).map(|t| t.time_ns).collect::<Vec<_>>(),
        [0, 40_000_000, 80_000_000]
    );
    let total: u64 = ticks[..ticks.len() - 1].iter().map(|t| t.plant_steps).sum();
    assert_eq!(total, 800);
}

#[test]
fn order_inside_an_instant_is_main_axis_plant() {
    // A log written by the three "processes" of a simulation loop.
    let mut log = Vec::new();
    for t in Scheduler::new(SchedulerConfig::riko106()).unwrap().take_while(|t| t.time_ns <= 80_000_000) {
        if t.main {
            log.push(("main", t.time_ns));
        }
        if t.axis {
            log.push(("axis", t.time_ns));
        }
        for k in 0..t.plant_steps {
            log.push(("plant", t.time_ns + k * 100_000));
        }
    }
    let at_80: Vec<&str> = log.iter().filter(|e| e.1 == 80_000_000).map(|e| e.0).collect();
    assert_eq!(at_80, ["main", "axis", "plant"]);
    // Times never go back.
    assert!(log.windows(2).all(|w| w[0].1 <= w[1].1));
}

#[test]
fn bad_periods_are_refused_with_field_and_value() {
    let s = |p, a, m| Scheduler::new(SchedulerConfig { plant_step_ns: p, axis_period_ns: a, main_period_ns: m });
    let e = s(0, 1_600_000, 10_000_000).unwrap_err();
    assert_eq!((e.block, e.field, e.value, e.rule), ("Scheduler", "plant_step_ns", 0.0, Rule::Positive));
    let e = s(100_000, 0, 10_000_000).unwrap_err();
    assert_eq!((e.field, e.value), ("axis_period_ns", 0.0));
    let e = s(300_000, 1_500_000, 10_000_000).unwrap_err();
    assert_eq!((e.field, e.value, e.rule), ("main_period_ns", 1e7, Rule::MultipleOf("plant_step_ns")));
    let e = s(1_000_000, 1_600_000, 10_000_000).unwrap_err();
    assert_eq!((e.field, e.value, e.rule), ("axis_period_ns", 1.6e6, Rule::MultipleOf("plant_step_ns")));
    assert!(s(400_000, 1_600_000, 10_000_000).is_ok());
}
