//! The identification experiment: a force step in contact (the loop of
//! Nemec & Zlajpah 1994 eq. 9 on the printed `G(z)` or the joint under the
//! split timing), then a small, bounded pseudo-random binary sequence added
//! to the command while the force sensor's noise is on the measured force.
//! The trace is what [`identify`](crate::identify::identify) fits: the
//! applied command `command_rad` and the measured force `force_n`.

use forcectl::ConfigError;
use forcectl::validate::Check;
use nalgebra::{UnitQuaternion, Vector6};

use super::step::{StepHook, StepPlant, StepResult, StepScenario, run_step_with};
use crate::sensor::{ForceSensor, ForceSensorConfig};

const CHECK: Check = Check::new("Excitation");

/// Feedback taps (bit numbers, 1-based) of maximum-length Fibonacci
/// shift registers of order 5 to 15 (period `2ⁿ − 1`).
const TAPS: [&[u32]; 11] = [
    &[5, 3],
    &[6, 5],
    &[7, 6],
    &[8, 6, 5, 4],
    &[9, 5],
    &[10, 7],
    &[11, 9],
    &[12, 11, 10, 4],
    &[13, 12, 11, 8],
    &[14, 13, 12, 2],
    &[15, 14],
];

/// A maximum-length pseudo-random binary sequence of ±1: a linear feedback
/// shift register of order `n` (5 to 15), period `2ⁿ − 1` bits, with
/// `2ⁿ⁻¹` ones and `2ⁿ⁻¹ − 1` minus ones per period; its spectrum is flat up
/// to the bit rate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Prbs {
    order: u32,
    state: u32,
}

impl Prbs {
    /// The sequence of order `order` (5 to 15), from the all-ones state.
    pub fn new(order: u32) -> Result<Self, ConfigError> {
        CHECK.within("prbs_order", order as f64, forcectl::Interval::closed(5.0, 15.0))?;
        Ok(Self { order, state: (1 << order) - 1 })
    }

    /// Bits per period, `2ⁿ − 1`.
    pub fn period(&self) -> usize {
        (1 << self.order) - 1
    }

    /// The next value, +1 or −1.
    pub fn next_value(&mut self) -> f64 {
        let taps = TAPS[(self.order - 5) as usize];
        let bit = taps.iter().fold(0, |acc, t| acc ^ (self.state >> (self.order - t)) & 1);
        let out = self.state & 1;
        self.state = (self.state >> 1) | (bit << (self.order - 1));
        if out == 1 { 1.0 } else { -1.0 }
    }
}

/// An identification experiment on one joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Excitation {
    /// The loop in contact: plant, stiffness, the holding gain, ξ, the
    /// force reference (the preload), the law's limits, the duration.
    pub scenario: StepScenario,
    /// Amplitude of the PRBS added to the command, rad (> 0, at most the
    /// law's `max_command`; `2 amplitude / T` at most its `max_rate`).
    pub amplitude: f64,
    /// Start of the excitation, ns (the force step settles before).
    pub start_ns: u64,
    /// Order of the PRBS (5 to 15); one bit per main period.
    pub prbs_order: u32,
    /// The force sensor on the measured force (its `F_z` channel is read).
    pub sensor: ForceSensorConfig,
}

impl Excitation {
    /// On the printed `G(z)` of Nemec & Zlajpah 1994 at 350 N/rad: a 30 N
    /// preload at the paper's 0.06 rad/N, settled for 25 s (the PI zero at
    /// 0.997 integrates slowly: τ ≈ 6.8 s), then a PRBS of order 10 (1023
    /// samples, 10.23 s) of ±1 rad (±16 N at the plant's DC gain, ±4.5 N at
    /// the Nyquist frequency), 35.5 s in all, the HEX-EB165-like sensor's
    /// noise (0.1 N) and resolution (0.05 N).
    pub fn printed(seed: u64) -> Self {
        Self {
            scenario: StepScenario { force_ref: 30.0, duration_ns: 35_500_000_000, ..StepScenario::riko106() },
            amplitude: 1.0,
            start_ns: 25_000_000_000,
            prbs_order: 10,
            sensor: ForceSensorConfig::hex_eb165(seed),
        }
    }

    /// The joint of Nemec & Zlajpah 1994 under the split timing (tracking
    /// feed-forward `K_t/n`, 20 ms loop delay) at 350 N/rad: 30 N at
    /// 1e-3 rad/N, from 3 s a PRBS of order 10 of ±0.01 rad (±3.5 N at DC).
    pub fn joint(seed: u64) -> Self {
        let plant = super::adaptive::Riko106Plant::Joint.step_plant();
        Self {
            scenario: StepScenario {
                plant,
                gain: 1e-3,
                force_ref: 30.0,
                duration_ns: 13_500_000_000,
                ..StepScenario::riko106()
            },
            amplitude: 0.01,
            start_ns: 3_000_000_000,
            prbs_order: 10,
            sensor: ForceSensorConfig::hex_eb165(seed),
        }
    }

    /// Main period, ns.
    pub fn period_ns(&self) -> u64 {
        match &self.scenario.plant {
            StepPlant::Tf(p) => p.period_ns(),
            StepPlant::Joint(j) => j.link.timing.main_period_ns,
        }
    }

    /// End of the excitation: one PRBS period after its start, or the end of
    /// the run.
    pub fn end_ns(&self) -> u64 {
        let bits = (1u64 << self.prbs_order) - 1;
        (self.start_ns + bits * self.period_ns()).min(self.scenario.duration_ns)
    }
}

/// What [`run_excitation`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct ExcitationRun {
    /// The run: `force_n` is the measured force (with the sensor's noise),
    /// `command_rad` the applied command (law plus excitation).
    pub result: StepResult,
    /// Start and end of the excitation, ns.
    pub window_ns: (u64, u64),
}

struct Hook {
    sensor: ForceSensor,
    prbs: Prbs,
    amplitude: f64,
    window: (u64, u64),
}

impl StepHook for Hook {
    fn measure(&mut self, _time_ns: u64, force: f64) -> f64 {
        let w = Vector6::new(0.0, 0.0, force, 0.0, 0.0, 0.0);
        self.sensor.measure(&w, &UnitQuaternion::identity())[2]
    }

    fn command(&mut self, time_ns: u64, q_d: f64) -> f64 {
        if time_ns >= self.window.0 && time_ns < self.window.1 {
            q_d + self.amplitude * self.prbs.next_value()
        } else {
            q_d
        }
    }
}

/// Runs the experiment.
///
/// Errors (block `"Excitation"`): `amplitude` not > 0, above the law's
/// `max_command`, or switching faster than its `max_rate`
/// (`2 amplitude / T`); `start_ns` not before the end of the run;
/// `prbs_order` outside 5 to 15; a bad sensor (block `"ForceSensor"`) or
/// scenario (those of [`run_step`](super::step::run_step)).
pub fn run_excitation(ex: &Excitation) -> Result<ExcitationRun, ConfigError> {
    let sc = &ex.scenario;
    CHECK.positive("amplitude", ex.amplitude)?;
    CHECK.within("amplitude", ex.amplitude, forcectl::Interval::open_closed(0.0, sc.max_command))?;
    let t = ex.period_ns() as f64 * 1e-9;
    CHECK.within("amplitude", ex.amplitude, forcectl::Interval::open_closed(0.0, sc.max_rate * t / 2.0))?;
    CHECK.within("start_ns", ex.start_ns as f64, forcectl::Interval::closed_open(0.0, sc.duration_ns as f64))?;
    let window = (ex.start_ns, ex.end_ns());
    let mut hook =
        Hook { sensor: ForceSensor::new(ex.sensor)?, prbs: Prbs::new(ex.prbs_order)?, amplitude: ex.amplitude, window };
    let result = run_step_with(sc, &mut hook)?;
    Ok(ExcitationRun { result, window_ns: window })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_prbs_order_has_the_maximum_period_and_is_balanced() {
        for order in 5..=15 {
            let mut p = Prbs::new(order).unwrap();
            let n = p.period();
            let first: Vec<f64> = (0..n).map(|_| p.next_value()).collect();
            let ones = first.iter().filter(|&&v| v > 0.0).count();
            assert_eq!(ones, n.div_ceil(2), "order {order}");
            // Repeats after exactly n bits and not before.
            let again: Vec<f64> = (0..n).map(|_| p.next_value()).collect();
            assert_eq!(first, again, "order {order}");
            let mut q = Prbs::new(order).unwrap();
            let start = q.state;
            let back = (1..n).find(|_| {
                q.next_value();
                q.state == start
            });
            assert_eq!(back, None, "order {order}: state repeats early");
        }
        assert!(Prbs::new(4).is_err() && Prbs::new(16).is_err());
    }
}
