//! The identification experiment: a force step in contact (the loop of
//! Nemec & Zlajpah 1994 eq. 9 on the printed `G(z)` or the joint under the
//! split timing), then a small, bounded pseudo-random binary sequence added
//! to the command while the force sensor's noise is on the measured force.
//! The trace is what [`identify`](crate::identify::identify) fits: the
//! applied command `command_rad` and the measured force `force_n`.
//!
//! [`ArmExcitation`] is the same experiment on the elastic-joint UR3 of
//! Pérez-Ubeda et al. 2020 (the cell of [`ur3`](super::ur3)) pressing its
//! ball on a plate; [`impulse_response`] measures that cell's own response
//! from command to force, noise-free and with the loop open, the truth an
//! identified model is checked against.

use forcectl::validate::Check;
use forcectl::{ConfigError, IncrementalPi, IncrementalPiConfig, OutputLimits};
use nalgebra::{SVector, UnitQuaternion, Vector6};

use super::step::{StepHook, StepPlant, StepResult, StepScenario, run_step_with};
use super::ur3::{Loop, Surface, Ur3, Ur3Error, sensor_config};
use crate::env::geometry::{Material, SurfaceContact};
use crate::robot::{Command, UR3_PERIOD_NS, Workcell, ur3};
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

    /// The shortest order (5 to 15) whose period covers `bits` bits (15 for
    /// more than `2¹⁵ − 1`).
    pub fn covering(bits: u64) -> u32 {
        (5..=15).find(|n| (1u64 << n) > bits).unwrap_or(15)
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

/// An identification experiment on the elastic-joint UR3 of Pérez-Ubeda et
/// al. 2020: the cell of [`Ur3::cell`] on the absolute position loop by the
/// Jacobian transpose, `τ = Jᵀ (K_px e − K_dx ẋ)` (Pérez-Ubeda et al. 2020
/// eq. 37, 1000 N/m and 40 N s/m: the loop under the velocity interface of
/// the paper's force control, [`Loop::Velocity`], and of the CLI's polishing
/// cell), the TCP pose its target, link encoders, the HEX-EB165 with
/// its noise (0.1 N) and 0.1 N resolution ([`sensor_config`]), a level
/// plate of `material`.
///
/// The command `u` is the depth of the commanded TCP below the height at
/// which the ball touches the plate, m (so that a larger command presses
/// harder); the force the normal force `−F_z` of the sensor's reading. A
/// slow integral law (Nemec & Zlajpah 1994 eq. 9 with `ξ = 0`) holds the
/// reference from the start (the arm at rest with the ball touching the
/// plate, the law's output at the preload's depth) at the loop gain
/// `hold_gain` per tick; from `start_ns` a PRBS of `±amplitude` m, one bit per 8 ms period, is added to
/// its command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmExcitation {
    /// The plate's material.
    pub material: Material,
    /// The force held, N (> 0).
    pub force_ref: f64,
    /// Loop gain `K_f K_se` of the integral hold per tick, in (0, 0.5];
    /// `K_se` is [`ArmExcitation::nominal_stiffness`].
    pub hold_gain: f64,
    /// Amplitude of the PRBS, m (> 0, less than the preload's depth
    /// `force_ref / K_se`, so that the ball does not lift off).
    pub amplitude: f64,
    /// Start of the PRBS, ns (the approach and the hold settle before).
    pub start_ns: u64,
    /// End of the run, ns (after `start_ns`).
    pub duration_ns: u64,
    /// Order of the PRBS (5 to 15).
    pub prbs_order: u32,
    /// Seed of the sensor's noise.
    pub seed: u64,
}

impl ArmExcitation {
    /// On `material`: 5 N held (the force of Pérez-Ubeda et al. 2020 §6),
    /// the hold at a loop gain of 0.03 per tick (τ ≈ 0.27 s), from 3 s a PRBS
    /// of order 11 whose amplitude gives ±1 N at the nominal stiffness, for
    /// 10 s (1250 samples).
    pub fn ur3(ur3: &Ur3, material: Material, seed: u64) -> Result<Self, Ur3Error> {
        let mut ex = Self {
            material,
            force_ref: 5.0,
            hold_gain: 0.03,
            amplitude: 0.0,
            start_ns: 3_000_000_000,
            duration_ns: 13_000_000_000,
            prbs_order: 11,
            seed,
        };
        ex.amplitude = 0.2 / ex.nominal_stiffness(ur3)?;
        Ok(ex)
    }

    /// The static stiffness from command to force, N/m: the loop's
    /// compliance along z at the pressing pose ([`Ur3::compliance_z`]) in
    /// series with the plate's.
    pub fn nominal_stiffness(&self, ur3: &Ur3) -> Result<f64, Ur3Error> {
        let q = ur3.joints(0.0, ur3::STROKE_Z)?;
        Ok(1.0 / (ur3.compliance_z(Loop::Velocity, &q) + 1.0 / self.material.stiffness))
    }

    /// The period, ns (the UR3's 8 ms).
    pub fn period_ns(&self) -> u64 {
        UR3_PERIOD_NS
    }

    /// End of the excitation: one PRBS period after its start, or the end
    /// of the run.
    pub fn end_ns(&self) -> u64 {
        let bits = (1u64 << self.prbs_order) - 1;
        (self.start_ns + bits * self.period_ns()).min(self.duration_ns)
    }
}

/// What [`run_arm_excitation`] and [`impulse_response`] record, one sample
/// per period.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ArmRun {
    /// Sample times, ns.
    pub time_ns: Vec<u64>,
    /// The applied command (law plus excitation), m.
    pub command: Vec<f64>,
    /// The measured normal force, N.
    pub force: Vec<f64>,
    /// Start and end of the excitation, ns.
    pub window_ns: (u64, u64),
}

impl ArmRun {
    /// Command and force inside the excitation window.
    pub fn window(&self) -> (Vec<f64>, Vec<f64>) {
        let keep = |k: &usize| self.time_ns[*k] >= self.window_ns.0 && self.time_ns[*k] < self.window_ns.1;
        let idx: Vec<usize> = (0..self.time_ns.len()).filter(keep).collect();
        (idx.iter().map(|&k| self.command[k]).collect(), idx.iter().map(|&k| self.force[k]).collect())
    }
}

/// The cell's loop: each period the normal force is read, `command(k,
/// force)` gives the depth, the cell runs one period to the pose at that
/// depth.
fn drive_arm(
    ur3: &Ur3,
    material: Material,
    sensor: ForceSensorConfig,
    periods: u64,
    mut command: impl FnMut(u64, f64) -> f64,
) -> Result<ArmRun, Ur3Error> {
    let (cell, _) = ur3.cell(Loop::Velocity, &Surface::nominal(material), 0.0, 0)?;
    // The same cell with the experiment's sensor, the arm at rest with the
    // ball touching the plate.
    let mut arm = cell.arm().clone();
    arm.rest_at(&ur3.joints(0.0, ur3::STROKE_Z)?);
    let env = SurfaceContact::new(cell.env().config().clone())?;
    let mut cell = Workcell::new(arm, cell.inner().clone(), env, Some(ForceSensor::new(sensor)?))?;
    let period = UR3_PERIOD_NS;
    let mut run = ArmRun::default();
    for k in 0..periods {
        let force = -cell.reading()[2];
        let u = command(k, force);
        run.time_ns.push(k * period);
        run.command.push(u);
        run.force.push(force);
        cell.period(&Command::Pose(ur3::stroke_pose(0.0, ur3::STROKE_Z - u)));
    }
    Ok(run)
}

/// Runs the experiment (see [`ArmExcitation`]).
///
/// Errors: `force_ref`, `amplitude` not > 0, `hold_gain` outside (0, 0.5],
/// `amplitude` not below the preload's depth, `start_ns` not before
/// `duration_ns` (block `"Excitation"`); a bad PRBS order; the UR3 model or
/// its reach ([`Ur3Error`]).
pub fn run_arm_excitation(ur3: &Ur3, ex: &ArmExcitation) -> Result<ArmRun, Ur3Error> {
    CHECK.positive("force_ref", ex.force_ref)?;
    CHECK.within("hold_gain", ex.hold_gain, forcectl::Interval::open_closed(0.0, 0.5))?;
    let k_se = ex.nominal_stiffness(ur3)?;
    let depth = ex.force_ref / k_se;
    CHECK.within("amplitude", ex.amplitude, forcectl::Interval::open(0.0, depth))?;
    CHECK.within("start_ns", ex.start_ns as f64, forcectl::Interval::closed_open(0.0, ex.duration_ns as f64))?;
    let mut prbs = Prbs::new(ex.prbs_order)?;
    let t = ex.period_ns() as f64 * 1e-9;
    // A pure integrator (ξ = 0) at K_f = hold_gain / K_se from the
    // preload's depth; the rate limit lets the excitation's bits through.
    let rate = 4.0 * ex.amplitude / t;
    let limits = OutputLimits { max: SVector::repeat(0.05), max_rate: SVector::repeat(rate), period: t };
    let gain = SVector::<f64, 1>::repeat(ex.hold_gain / k_se);
    let mut law = IncrementalPi::new(IncrementalPiConfig { gain, xi: SVector::zeros(), limits })?;
    law.reset(&SVector::repeat(depth), &SVector::zeros());
    let window = (ex.start_ns, ex.end_ns());
    let periods = ex.duration_ns.div_ceil(ex.period_ns());
    let mut run = drive_arm(ur3, ex.material, sensor_config(ex.seed), periods, |k, force| {
        let hold = law.step(&SVector::repeat(ex.force_ref - force))[0];
        let now = k * ex.period_ns();
        if now >= window.0 && now < window.1 { hold + ex.amplitude * prbs.next_value() } else { hold }
    })?;
    run.window_ns = window;
    Ok(run)
}

/// The sampled impulse response from command to force of the experiment's
/// cell, measured in the simulator itself (not from a model): noise-free
/// (the sensor's sampling kept, its noise and resolution removed), the loop
/// open at the command `depth` m (held from the start, the pulse after
/// `settle_ns`), the force with a pulse of `pulse` m at one tick minus the
/// force without it, per metre, for `taps` ticks from the pulse.
pub fn impulse_response(
    ur3: &Ur3,
    ex: &ArmExcitation,
    depth: f64,
    pulse: f64,
    settle_ns: u64,
    taps: usize,
) -> Result<Vec<f64>, Ur3Error> {
    let sensor = ForceSensorConfig { noise_std: Vector6::zeros(), resolution: Vector6::zeros(), ..sensor_config(0) };
    let at = settle_ns / ex.period_ns();
    let periods = at + taps as u64;
    let force = |p: f64| {
        drive_arm(ur3, ex.material, sensor, periods, |k, _| depth + if k == at { p } else { 0.0 }).map(|r| r.force)
    };
    let (base, hit) = (force(0.0)?, force(pulse)?);
    Ok((0..taps).map(|j| (hit[at as usize + j] - base[at as usize + j]) / pulse).collect())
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
