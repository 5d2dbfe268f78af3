//! Fault injection: Nemec & Zlajpah's adaptive single joint pressing at 60 N while
//! one thing goes wrong — the sensor, the contact, the exchange between the
//! two CPUs, or the main loop's timing.
//!
//! # The run
//!
//! Every fault runs on [`run_adaptive_with`]: Nemec & Zlajpah's joint under the split
//! timing ([`Riko106Plant::Joint`]: 10 ms main CPU, 1.6 ms axis CPU, 20 ms loop
//! delay, the analog anti-alias filter), the core's [`ForceController`] with
//! `Adaptive<IncrementalPi>` at the design of the stiffness experiments
//! ([`Experiment`], `ξ` = 0.8, ζ = 0.5), resting on the 350 N/rad surface at
//! `t = 0` with the reference stepping to [`FORCE`] = 60 N. The controller is
//! configured as a task would be:
//!
//! | limit | value | why |
//! |---|---|---|
//! | guard force stop | [`MAX_FORCE`] = 90 N = 1.5 F_d | above the working force with the transients of every fault below it |
//! | guard speed, law rate | [`MAX_SPEED`] = 0.5 rad/s | the rise 0 → 60 N is rate limited (no overshoot: the peak is 60.00 N) |
//! | axis CPU speed | [`MAX_SPEED`] on the interpolated set-point | the cubic interpolation alone overshoots a ramp from rest by 4/3 |
//! | sensor range | [`SENSOR_RANGE`] = 200 N | Pérez-Ubeda et al.'s HEX-EB165 |
//!
//! The main loop around the controller (the part a firmware writes) is the
//! run's supervisor: it steps the controller with the sensor's sequence
//! numbers ([`ForceController::step_sequenced`]), runs the main-tick
//! watchdog ([`TickMonitor`], ±[`TICK_TOLERANCE_NS`]), reads the axis
//! side's starvation ([`AxisLink::starved_ns`](forcectl::timing::AxisLink::starved_ns)),
//! clears a latched force stop after [`CLEAR_AFTER_TICKS`] good readings
//! within the limit and engages the law on the held command (bumpless), and
//! in the hold cross-checks the sensor against the motor-side force estimate
//! ([`CrossCheck`]: Nemec & Zlajpah's joint holds the contact force with its velocity
//! loop's integrator, `F = K_i K_vi z / (n R)`).
//!
//! # The faults, their detection and the response
//!
//! | fault ([`FaultKind`]) | injected | flagged by | response |
//! |---|---|---|---|
//! | NaN bursts | 5 ticks NaN, 5 good, ×5 from 1.5 s | [`SensorFault::NotFinite`](forcectl::SensorFault::NotFinite), same tick | command held, law not stepped; continues on the next good sample |
//! | dropout | no new sample 50–550 ms (in the rise): the driver hands out its last one | [`SensorFault::Stale`](forcectl::SensorFault::Stale) (sequence number), same tick | held; the rise continues after it |
//! | spike | 600 N (10 F_d) single samples, every 23rd tick, 1.5–2 s | [`SensorFault::OutOfRange`](forcectl::SensorFault::OutOfRange), same tick | the sample is discarded |
//! | saturation | the reading pinned at full scale (200 N) 1.5–1.8 s | [`GuardFault::ForceLimit`](forcectl::GuardFault::ForceLimit), same tick | stop (latched, command held); cleared after 5 good ticks, law engaged on the held command |
//! | bias drift | −[`DRIFT_RATE`] = −0.2 N/s from 1.5 s | [`SensorFault::Inconsistent`](forcectl::SensorFault::Inconsistent) ([`CrossCheck`], ±10 N), the tick the bias passes the tolerance | stop (held); re-calibration ([`RECALIBRATE_AFTER_NS`] later), then resumes |
//! | contact loss | the surface drops away by 0.25 rad at 1.5 s | the contact flag, the tick the reading falls below 1 N | the law re-approaches at ≤ [`MAX_SPEED`] |
//! | stiffness jump | ×10, force continuous, at 60 ms (in the rise) | the estimate leaves ±50 % of its value | the adaptive gain follows |
//! | lost set-points | 3 in a row, then every 7th, 50–350 ms (in the rise) | starvation, the first axis tick past the segment | the axis holds, then catches up at ≤ [`MAX_SPEED`] |
//! | late set-points | every third 6 ms late, 50–350 ms | starvation, as above | as above |
//! | main-loop overrun | a tick 6 ms late, 3 skipped, 3 ticks 9 ms late, 50–350 ms | starvation, then [`TickFault::Late`] on the late tick | the late tick is an ordinary tick; the axis held meanwhile |
//!
//! # Protections, and what happens without them
//!
//! [`FaultSpec`] turns off a fault's own detection
//! ([`without_detection`](FaultSpec::without_detection)), the speed limits
//! ([`without_speed_limit`](FaultSpec::without_speed_limit)) or the axis
//! CPU's speed limit alone
//! ([`without_axis_speed_limit`](FaultSpec::without_axis_speed_limit)). The
//! detection off: the dropout without sequence numbers (the old reading comes
//! as new, the law integrates it), the spike without the range check and the
//! force stop, the saturation without the force stop, the drift without the
//! cross-check, the stiffness jump with the fixed gain. The NaN check cannot be
//! turned off (and the law holds a non-finite error on its own), nor can the
//! contact flag or the starvation (the interpolator holds the last knot by
//! construction). `tests/reliability_faults.rs` shows, with numbers, which
//! claims fail without which protection; RELIABILITY.md (rows S1–S10) lists
//! them.
//!
//! ```
//! use forcectl_sim::scenario::faults::{FaultKind, FaultSpec, MAX_FORCE, experiment, run_fault};
//! let ex = experiment().unwrap();
//! let o = run_fault(&ex, &FaultSpec::new(FaultKind::Spike)).unwrap();
//! assert!(o.peak_force < MAX_FORCE);
//! assert_eq!(o.flag_delay_ticks(1_500_000_000), Some(0.0)); // flagged on the spike's own tick
//! ```

use forcectl::ForceLaw;
use forcectl::controller::{ControllerInput, Fault as ControllerFault, ForceController};
use forcectl::sensor::{CrossCheck, CrossCheckConfig};
use forcectl::timing::{SetPoint, TickFault, TickMonitor, TickMonitorConfig};
use nalgebra::Vector1;

use super::adaptive::{
    AdaptiveResult, ChangeMode, ControllerLimits, GainMode, Handover, MainTickView, MainTiming, Perturbation,
    ReferenceStep, Riko106Plant, Sample, StiffnessChange, run_adaptive_with,
};
use super::stiffness::{Experiment, XI};
use crate::design::DesignError;

/// The force reference, N, from `t = 0` (the joint starts at rest on the
/// surface).
pub const FORCE: f64 = 60.0;
/// The guard's force stop, N: 1.5 × [`FORCE`].
pub const MAX_FORCE: f64 = 1.5 * FORCE;
/// The guard's speed limit and the law's rate limit, rad/s.
pub const MAX_SPEED: f64 = 0.5;
/// The conditioner's measuring range, N (the rated range of Pérez-Ubeda et al.'s
/// HEX-EB165).
pub const SENSOR_RANGE: f64 = 200.0;
/// The main period `T_m`, ns.
pub const MAIN_NS: u64 = 10_000_000;
/// Jitter of the main tick accepted by the watchdog, ns.
pub const TICK_TOLERANCE_NS: u64 = 1_000_000;
/// A latched force stop is cleared after this many main ticks in a row of
/// good readings within the force limit.
pub const CLEAR_AFTER_TICKS: u32 = 5;
/// Rate of the slow bias drift, N/s.
pub const DRIFT_RATE: f64 = 0.2;
/// Tolerance of the cross-check of the sensor against the motor-side force
/// estimate, N.
pub const CROSS_CHECK_TOLERANCE: f64 = 10.0;
/// The cross-check runs from this long after the start (the rise to the
/// reference is over), ns.
pub const CROSS_CHECK_FROM_NS: u64 = 1_000_000_000;
/// After a cross-check fault the bias is re-calibrated this long later, ns.
pub const RECALIBRATE_AFTER_NS: u64 = 1_000_000_000;
/// How far the surface drops away, rad (the joint presses 60/350 = 0.171 rad
/// into it).
pub const SURFACE_DROP: f64 = 0.25;
/// Factor of the stiffness jump.
pub const STIFFNESS_FACTOR: f64 = 10.0;
/// The settling band of the recovery, fraction of [`FORCE`].
pub const BAND: f64 = 0.05;

/// The faults injected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FaultKind {
    /// Bursts of NaN readings: 5 ticks NaN, 5 good, five times.
    NanBurst,
    /// The sensor delivers no new sample for 500 ms (the driver hands out
    /// its last sample again), during the rise to the reference.
    Dropout,
    /// Single samples reading 10 × [`FORCE`], every 23rd tick for 0.5 s.
    Spike,
    /// The reading pinned at the sensor's full scale ([`SENSOR_RANGE`]) for 300 ms.
    Saturation,
    /// The bias drifts at [`DRIFT_RATE`] from 1.5 s on.
    BiasDrift,
    /// The surface drops away by [`SURFACE_DROP`].
    ContactLoss,
    /// The contact stiffness jumps by [`STIFFNESS_FACTOR`] during the rise,
    /// force continuous.
    StiffnessJump,
    /// Set-points lost in the exchange: three in a row, then every 7th, for 300 ms.
    LostSetPoints,
    /// Set-points handed over 6 ms late, every third, for 300 ms.
    LateSetPoints,
    /// The main loop overruns: a tick 6 ms late, three ticks skipped, three
    /// ticks 9 ms late.
    Overrun,
}

impl FaultKind {
    /// Every fault, in the order of RELIABILITY.md (rows S1…S10).
    pub const ALL: [FaultKind; 10] = [
        FaultKind::NanBurst,
        FaultKind::Dropout,
        FaultKind::Spike,
        FaultKind::Saturation,
        FaultKind::BiasDrift,
        FaultKind::ContactLoss,
        FaultKind::StiffnessJump,
        FaultKind::LostSetPoints,
        FaultKind::LateSetPoints,
        FaultKind::Overrun,
    ];

    /// When the fault acts: from the first time to the end of the window
    /// (excluded), ns. An event (the contact loss, the stiffness jump) has
    /// both at its time; the drift lasts to the end of the run.
    pub const fn window_ns(self) -> (u64, u64) {
        match self {
            FaultKind::NanBurst | FaultKind::Spike => (1_500_000_000, 2_000_000_000),
            FaultKind::Dropout => (50_000_000, 550_000_000),
            FaultKind::Saturation => (1_500_000_000, 1_800_000_000),
            FaultKind::BiasDrift => (1_500_000_000, u64::MAX),
            FaultKind::ContactLoss => (1_500_000_000, 1_500_000_000),
            FaultKind::StiffnessJump => (60_000_000, 60_000_000),
            FaultKind::LostSetPoints | FaultKind::LateSetPoints | FaultKind::Overrun => (50_000_000, 350_000_000),
        }
    }
}

/// One fault run: the fault, which protections are on, how long.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultSpec {
    /// The fault.
    pub kind: FaultKind,
    /// The fault's own detection (see the module docs for each fault's);
    /// `false` turns off only that one.
    pub detection: bool,
    /// The guard's speed limit and the law's rate limit ([`MAX_SPEED`]);
    /// `false`: out of the way (10⁵ rad/s).
    pub speed_limit: bool,
    /// The axis CPU's speed limit on its set-point ([`MAX_SPEED`]); `false`:
    /// none.
    pub axis_speed_limit: bool,
    /// Simulated duration, ns.
    pub duration_ns: u64,
}

impl FaultSpec {
    /// The run of `kind` with every protection on: 3 s (the drift: 60 s).
    pub const fn new(kind: FaultKind) -> Self {
        let duration_ns = match kind {
            FaultKind::BiasDrift => 60_000_000_000,
            _ => 3_000_000_000,
        };
        Self { kind, detection: true, speed_limit: true, axis_speed_limit: true, duration_ns }
    }

    /// The same run without the fault's detection.
    #[must_use]
    pub const fn without_detection(self) -> Self {
        Self { detection: false, ..self }
    }

    /// The same run without any speed limit: the guard's, the law's and
    /// the axis CPU's.
    #[must_use]
    pub const fn without_speed_limit(self) -> Self {
        Self { speed_limit: false, axis_speed_limit: false, ..self }
    }

    /// The same run without the axis CPU's speed limit.
    #[must_use]
    pub const fn without_axis_speed_limit(self) -> Self {
        Self { axis_speed_limit: false, ..self }
    }

    /// The same run, `duration_ns` long.
    #[must_use]
    pub const fn lasting(self, duration_ns: u64) -> Self {
        Self { duration_ns, ..self }
    }
}

/// A fault as the controller or the main loop's monitors flagged it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Flag {
    /// The controller's output carried a fault.
    Controller(ControllerFault),
    /// The cross-check against the motor-side force estimate.
    CrossCheck,
    /// The main-loop watchdog.
    Tick(TickFault),
    /// The axis side was starved: ns past the end of its segment.
    Starved(u64),
    /// The force axis, in contact at the previous tick, is no longer.
    ContactLost,
    /// The stiffness estimate left ±50 % of the value it had before.
    StiffnessChanged,
}

/// What a fault run measured.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultOutcome {
    /// The run.
    pub spec: FaultSpec,
    /// The trace of the run ([`run_adaptive_with`]).
    pub result: AdaptiveResult,
    /// The limits the controller ran with.
    pub limits: ControllerLimits,
    /// Every flag raised at or after the fault's onset: time (ns) and what.
    pub flags: Vec<(u64, Flag)>,
    /// Largest true contact force over the run, N (at every plant step).
    pub peak_force: f64,
    /// Largest `|Δq_d| / T_m` of the guarded command between main ticks,
    /// rad/s.
    pub peak_command_speed: f64,
    /// Largest `|q̇|` of the axis set-point at the axis ticks, rad/s.
    pub peak_axis_speed: f64,
    /// When the controller was stopped (a latched force stop, or held on a
    /// cross-check fault), ns, and when it resumed.
    pub stops: Vec<(u64, Option<u64>)>,
    /// The true contact force at every main tick: time (ns) and force (N).
    pub true_force: Vec<(u64, f64)>,
}

impl FaultOutcome {
    /// The first flag at or after the onset.
    pub fn first_flag(&self) -> Option<(u64, Flag)> {
        self.flags.first().copied()
    }

    /// Main periods from `from_ns` to the first flag at or after it.
    pub fn flag_delay_ticks(&self, from_ns: u64) -> Option<f64> {
        let (t, _) = self.flags.iter().find(|(t, _)| *t >= from_ns)?;
        Some((t - from_ns) as f64 / MAIN_NS as f64)
    }

    /// Time after `from_ns` from which the true contact force, sampled at
    /// the main ticks, stays within ±[`BAND`] of [`FORCE`] to the end of the
    /// run, s; `None` if the last sample is outside.
    pub fn settled_after_s(&self, from_ns: u64) -> Option<f64> {
        let outside = |f: f64| (f - FORCE).abs() > BAND * FORCE;
        let after: Vec<_> = self.true_force.iter().filter(|(t, _)| *t >= from_ns).collect();
        match after.iter().rposition(|(_, f)| outside(*f)) {
            None => after.first().map(|(t, _)| (t - from_ns) as f64 * 1e-9),
            Some(k) => after.get(k + 1).map(|(t, _)| (t - from_ns) as f64 * 1e-9),
        }
    }

    /// When recovery is judged from, ns: the end of the fault or of the
    /// last stop, whichever is later; for a fault that lasts to the end of
    /// the run (the drift), the end of the last stop (the re-calibration).
    pub fn recovery_from_ns(&self) -> u64 {
        let end = self.spec.kind.window_ns().1;
        let resumed = self.stops.iter().filter_map(|(_, e)| *e).max();
        match resumed {
            Some(r) if end >= self.spec.duration_ns => r,
            Some(r) => r.max(end),
            None => end.min(self.spec.duration_ns),
        }
    }

    /// Time after [`recovery_from_ns`](Self::recovery_from_ns) from which
    /// the measured force stays within ±[`BAND`] of the reference, s.
    pub fn recovered_after_s(&self) -> Option<f64> {
        self.settled_after_s(self.recovery_from_ns())
    }

    /// Whether the controller was stopped at the end of the run.
    pub fn stopped_at_end(&self) -> bool {
        self.stops.last().is_some_and(|(_, end)| end.is_none())
    }
}

/// The fault injector and the main loop's supervisor of a fault run.
struct Injector {
    spec: FaultSpec,
    onset_ns: u64,
    cleared_ns: u64,
    /// The last sample handed to the controller.
    last: Sample,
    monitor: TickMonitor,
    cross_check: CrossCheck<f64, 1>,
    /// Bias re-calibration due at this time (after a cross-check fault).
    recalibrate_at: Option<u64>,
    flags: Vec<(u64, Flag)>,
    was_in_contact: bool,
    /// Stiffness estimate before the onset.
    estimate_before: Option<f64>,
    stiffness_flagged: bool,
    peak_force: f64,
    peak_axis_speed: f64,
    last_command: Option<f64>,
    peak_command_speed: f64,
    good_ticks: u32,
    /// The command held on a cross-check fault.
    held: Option<f64>,
    stops: Vec<(u64, Option<u64>)>,
    true_force: Vec<(u64, f64)>,
}

impl Injector {
    fn active(&self, t: u64) -> bool {
        t >= self.onset_ns && t < self.cleared_ns
    }

    /// Main ticks since the onset.
    fn tick_index(&self, t: u64) -> u64 {
        (t - self.onset_ns) / MAIN_NS
    }

    fn flag(&mut self, t: u64, f: Flag) {
        if t >= self.onset_ns {
            self.flags.push((t, f));
        }
    }

    fn stop(&mut self, t: u64) {
        if !self.stopped() {
            self.stops.push((t, None));
        }
    }

    fn resume(&mut self, t: u64) {
        if let Some((_, end)) = self.stops.last_mut()
            && end.is_none()
        {
            *end = Some(t);
        }
    }

    /// The command handed over at this tick.
    fn note_command(&mut self, q: f64) {
        if let Some(p) = self.last_command {
            self.peak_command_speed = self.peak_command_speed.max((q - p).abs() / (MAIN_NS as f64 * 1e-9));
        }
        self.last_command = Some(q);
    }

    fn stopped(&self) -> bool {
        self.stops.last().is_some_and(|(_, end)| end.is_none())
    }

    /// The bias in the reading at `t`, N.
    fn drift(&self, t: u64) -> f64 {
        if self.spec.kind == FaultKind::BiasDrift && t >= self.onset_ns {
            -DRIFT_RATE * (t - self.onset_ns) as f64 * 1e-9
        } else {
            0.0
        }
    }
}

/// Nemec & Zlajpah's joint: the contact force that the velocity loop's integrator
/// holds, `F = K_i K_vi z / (n R)` (exact at rest; see
/// [`JointPlant::reset`](crate::plant::JointPlant::reset)).
fn motor_side_force(state: [f64; 3]) -> f64 {
    let p = Riko106Plant::joint_params();
    p.k_i * p.k_vi * state[2] / (p.n * p.r)
}

fn input(view: &MainTickView<'_>) -> ControllerInput<f64, 1, 1> {
    let v = Vector1::new;
    ControllerInput {
        raw: v(view.sample.value),
        gravity: v(0.0),
        force_ref: v(view.force_ref),
        path: v(0.0),
        position: v(view.position),
        velocity: v(0.0),
    }
}

impl Perturbation for Injector {
    fn main_timing(&mut self, slot_ns: u64) -> MainTiming {
        if self.spec.kind != FaultKind::Overrun || !self.active(slot_ns) {
            return MainTiming::OnTime;
        }
        match self.tick_index(slot_ns) {
            0 => MainTiming::Late(6_000_000),
            10..=12 => MainTiming::Skipped,
            20 | 23 | 26 => MainTiming::Late(9_000_000),
            _ => MainTiming::OnTime,
        }
    }

    fn sample(&mut self, t_ns: u64, reading: f64, sequence: u32) -> Sample {
        let mut s = Sample { value: reading + self.drift(t_ns), sequence };
        if self.active(t_ns) {
            let k = self.tick_index(t_ns);
            match self.spec.kind {
                FaultKind::NanBurst if k % 10 < 5 => s.value = f64::NAN,
                FaultKind::Dropout => {
                    s.value = self.last.value;
                    // A sensor link with sequence numbers says the sample is
                    // the old one; without them the old value comes as new.
                    if self.spec.detection {
                        s.sequence = self.last.sequence;
                    }
                }
                FaultKind::Spike if k.is_multiple_of(23) => s.value = 10.0 * FORCE,
                FaultKind::Saturation => s.value = SENSOR_RANGE,
                _ => {}
            }
        }
        self.last = s;
        s
    }

    fn supervise<L: ForceLaw<f64, 1>>(
        &mut self,
        view: &MainTickView<'_>,
        ctl: &mut ForceController<f64, L, 1, 1>,
    ) -> Option<f64> {
        let t = view.t_ns;
        self.true_force.push((t, view.true_force));
        if let Some(f) = self.monitor.tick(t) {
            self.flag(t, Flag::Tick(f));
        }
        if let Some(f) = view.output.fault {
            self.flag(t, Flag::Controller(f));
        }
        let contact = view.output.contact[0];
        if self.was_in_contact && !contact {
            self.flag(t, Flag::ContactLost);
        }
        self.was_in_contact = contact;

        // The adaptation's view of the contact: its estimate moving away.
        let estimate = view.estimate.filter(|_| self.spec.kind == FaultKind::StiffnessJump);
        if t < self.onset_ns {
            self.estimate_before = estimate;
        } else if let (Some(before), Some(now)) = (self.estimate_before, estimate)
            && !self.stiffness_flagged
            && (now / before - 1.0).abs() > 0.5
        {
            self.stiffness_flagged = true;
            self.flag(t, Flag::StiffnessChanged);
        }

        // A latched force stop: cleared once the readings have been good and
        // within the force limit for CLEAR_AFTER_TICKS ticks, then the law
        // is engaged on the held command (bumpless).
        if ctl.guard().latched().is_some() {
            self.stop(t);
            let good =
                !matches!(view.output.fault, Some(ControllerFault::Sensor(_))) && view.sample.value.abs() <= MAX_FORCE;
            self.good_ticks = if good { self.good_ticks + 1 } else { 0 };
            if self.good_ticks >= CLEAR_AFTER_TICKS {
                let held = *ctl.guard().command();
                ctl.clear_fault();
                ctl.engage(&held, &input(view));
                self.good_ticks = 0;
                self.resume(t);
            }
        }

        // The cross-check against the motor-side estimate, in the hold. On
        // a disagreement the robot is held: the law is engaged on the held
        // command every tick (so that it resumes from there), and the bias is
        // re-calibrated RECALIBRATE_AFTER_NS later.
        if self.spec.kind == FaultKind::BiasDrift
            && self.spec.detection
            && t >= CROSS_CHECK_FROM_NS
            && let Some(state) = view.joint
        {
            if self.held.is_none() {
                // The conditioned force: after a re-calibration without the drift.
                let measured = Vector1::new(view.output.force[0]);
                let estimate = Vector1::new(motor_side_force(state));
                if self.cross_check.step(&measured, &estimate).is_some() {
                    self.flag(t, Flag::CrossCheck);
                    // The command of the previous tick: this tick's is not sent.
                    self.held = Some(self.last_command.unwrap_or_default());
                    self.recalibrate_at = Some(t + RECALIBRATE_AFTER_NS);
                    self.stop(t);
                }
            }
            if let Some(held) = self.held {
                ctl.engage(&Vector1::new(held), &input(view));
                if self.recalibrate_at.is_some_and(|at| t >= at) {
                    // CALIBRATE FS: what a bias calibration out of contact
                    // measures is the drift; force control resumes from the
                    // held command at the next tick.
                    if ctl.conditioner_mut().set_bias(&Vector1::new(self.drift(t))).is_ok() {
                        self.held = None;
                        self.recalibrate_at = None;
                        self.cross_check.reset();
                        self.resume(t);
                        self.note_command(held);
                        return Some(held);
                    }
                }
            }
        }

        let q = self.held.unwrap_or(view.output.command[0]);
        self.note_command(q);
        self.held
    }

    fn handover(&mut self, t_ns: u64) -> Handover {
        if !self.active(t_ns) {
            return Handover::OnTime;
        }
        let k = self.tick_index(t_ns);
        match self.spec.kind {
            FaultKind::LostSetPoints if k < 3 || k % 7 == 3 => Handover::Lost,
            FaultKind::LateSetPoints if k.is_multiple_of(3) => Handover::Late(6_000_000),
            _ => Handover::OnTime,
        }
    }

    fn axis_tick(&mut self, t_ns: u64, setpoint: &SetPoint<f64, 1>, starved_ns: Option<u64>) {
        self.peak_axis_speed = self.peak_axis_speed.max(setpoint.velocity[0].abs());
        if let Some(s) = starved_ns {
            self.flag(t_ns, Flag::Starved(s));
        }
    }

    fn surface_shift(&mut self, t_ns: u64) -> f64 {
        if self.spec.kind == FaultKind::ContactLoss && t_ns >= self.onset_ns { SURFACE_DROP } else { 0.0 }
    }

    fn plant_step(&mut self, _t_ns: u64, force: f64) {
        self.peak_force = self.peak_force.max(force.abs());
    }
}

/// The design the fault runs use: Nemec & Zlajpah's joint under the split timing,
/// `ξ` = [`XI`], `K_f` for ζ = 0.5 (two root-locus gain searches).
pub fn experiment() -> Result<Experiment, DesignError> {
    Experiment::new(Riko106Plant::Joint, XI)
}

/// Runs one fault on `ex`'s joint.
pub fn run_fault(ex: &Experiment, spec: &FaultSpec) -> Result<FaultOutcome, DesignError> {
    let kind = spec.kind;
    let gain_mode =
        if kind == FaultKind::StiffnessJump && !spec.detection { GainMode::Fixed } else { GainMode::Adaptive };
    let mut sc = ex.scenario(gain_mode, 1.0, false);
    sc.reference = vec![ReferenceStep { at_ns: 0, force: FORCE }];
    sc.change = None;
    sc.duration_ns = spec.duration_ns;
    let (onset_ns, cleared_ns) = kind.window_ns();
    if kind == FaultKind::StiffnessJump {
        sc.change =
            Some(StiffnessChange { at_ns: onset_ns, factor: STIFFNESS_FACTOR, mode: ChangeMode::ForceContinuous });
    }
    let off = ControllerLimits::OUT_OF_THE_WAY;
    let speed = if spec.speed_limit { MAX_SPEED } else { off.max_speed };
    sc.max_rate = speed;
    let mut limits = ControllerLimits {
        sensor_range: SENSOR_RANGE,
        stuck_samples: 0,
        max_speed: speed,
        max_force: MAX_FORCE,
        axis_max_speed: if spec.axis_speed_limit { Some(MAX_SPEED) } else { None },
    };
    if !spec.detection {
        match kind {
            FaultKind::Spike => {
                limits.sensor_range = off.sensor_range;
                limits.max_force = off.max_force;
            }
            FaultKind::Saturation => limits.max_force = off.max_force,
            _ => {}
        }
    }
    let mut inj = Injector {
        spec: *spec,
        onset_ns,
        cleared_ns,
        last: Sample { value: 0.0, sequence: 0 },
        monitor: TickMonitor::new(TickMonitorConfig { period_ns: MAIN_NS, tolerance_ns: TICK_TOLERANCE_NS })?,
        cross_check: CrossCheck::new(CrossCheckConfig { tolerance: Vector1::new(CROSS_CHECK_TOLERANCE), samples: 1 })?,
        recalibrate_at: None,
        flags: Vec::new(),
        was_in_contact: false,
        estimate_before: None,
        stiffness_flagged: false,
        peak_force: 0.0,
        peak_axis_speed: 0.0,
        last_command: None,
        peak_command_speed: 0.0,
        good_ticks: 0,
        held: None,
        stops: Vec::new(),
        true_force: Vec::new(),
    };
    let result = run_adaptive_with(&sc, &limits, &mut inj)?;
    Ok(FaultOutcome {
        spec: *spec,
        result,
        limits,
        flags: inj.flags,
        peak_force: inj.peak_force,
        peak_command_speed: inj.peak_command_speed,
        peak_axis_speed: inj.peak_axis_speed,
        stops: inj.stops,
        true_force: inj.true_force,
    })
}
