#![allow(missing_docs)]
use forcectl_sim::scenario::faults::*;
fn show(ex: &forcectl_sim::scenario::Experiment, spec: FaultSpec, label: &str) {
    let o = run_fault(ex, &spec).unwrap();
    let (on, _) = spec.kind.window_ns();
    println!("{:?} {label} peakF={:.3} cmdV={:.4} axisV={:.4} flag={:?} ticks={:?} rec_from={} rec={:?} losses={} stops={:?} end_stopped={} minF_after={:.2}",
        spec.kind, o.peak_force, o.peak_command_speed, o.peak_axis_speed, o.first_flag(), o.flag_delay_ticks(on), o.recovery_from_ns(), o.recovered_after_s(), o.result.contact_losses(), &o.stops[..o.stops.len().min(3)], o.stopped_at_end(), 0.0);
}
#[test]
fn explore() {
    let ex = experiment().unwrap();
    for kind in FaultKind::ALL {
        let s = FaultSpec::new(kind);
        show(&ex, s, "ON");
        show(&ex, s.without_detection(), "nodet");
        show(&ex, s.without_detection().without_speed_limit(), "nodet-nospeed");
        show(&ex, s.without_speed_limit(), "nospeed");
        show(&ex, s.without_axis_speed_limit(), "noaxis");
    }
    show(&ex, FaultSpec::new(FaultKind::BiasDrift).without_detection().lasting(160_000_000_000), "nodet160");
}
