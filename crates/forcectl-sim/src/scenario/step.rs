//! Force step response of the incremental PI (Nemec & Zlajpah 1994 eq. 9) on one joint.

use forcectl::law::{IncrementalPi, IncrementalPiConfig, OutputLimits};
use forcectl::timing::{AxisLink, AxisLinkConfig, SetPoint};
use forcectl::validate::Check;
use forcectl::{ConfigError, Interval, Rule};
use nalgebra::Vector1;

use crate::env::{AntiAlias, Contact, ContactConfig};
use crate::metrics::{StepMetrics, StepSpec, step_metrics};
use crate::plant::{JointParams, JointPlant, JointPlantConfig, PositionLoop, TfPlant};
use crate::scheduler::{Scheduler, SchedulerConfig};
use crate::trace::Trace;

const CHECK: Check = Check::new("StepScenario");

/// Capacity of the main → axis exchange (set-points in flight).
pub const EXCHANGE_CAPACITY: usize = 8;

/// The joint under the split timing of Nemec & Zlajpah 1994 §3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplitJoint {
    /// The joint model.
    pub params: JointParams,
    /// Fine plant step, ns (divides both CPU periods; e.g. 100 µs).
    pub plant_step_ns: u64,
    /// Main and axis periods, exchange delay, knot velocities of the axis
    /// interpolator (Nemec & Zlajpah 1994: 10 ms, 1.6 ms, one main tick, i.e. 20 ms of loop
    /// delay).
    pub link: AxisLinkConfig,
    /// Pole of the analog anti-alias filter on the force, rad/s (Nemec & Zlajpah 1994: 50).
    pub antialias_pole: f64,
}

impl SplitJoint {
    /// Nemec & Zlajpah's joint, 100 µs plant step, the default split timing, a = 50 rad/s.
    pub fn riko106() -> Self {
        Self {
            params: JointParams::riko106(),
            plant_step_ns: 100_000,
            link: AxisLinkConfig::default(),
            antialias_pole: 50.0,
        }
    }
}

/// What the force loop drives.
#[derive(Clone, Debug, PartialEq)]
pub enum StepPlant {
    /// A strictly proper discrete plant at the force loop's period (its
    /// period is the main period), from `q_d` to the filtered joint position:
    /// Nemec & Zlajpah's `G(z)` already contains the anti-alias filter and the
    /// sample of delay. The contact acts on its output:
    /// `F = K_se max(0, y − q_c)` — exact in contact; on leaving contact it
    /// clips the filtered position rather than filtering the clipped force,
    /// the price of a plant that has no unfiltered position.
    Tf(TfPlant),
    /// [`JointPlant`] with its position loop on the axis CPU, fed by the
    /// core's [`AxisLink`] (delay line and cubic interpolation), the
    /// unilateral contact on the joint position and the analog anti-alias
    /// filter on the force, all at the fine step.
    Joint(SplitJoint),
}

/// A force step on one joint in contact.
///
/// At `t = 0` the joint rests on the surface (`q = q_c = 0`, no force), the
/// law's output is 0, and the force reference steps from 0 to `force_ref`.
/// Every main tick (time `t_k`): the measured force `F(t_k)` is sampled,
/// the law computes `q_d(k) = q_d(k−1) + K_f (e(k) − ξ e(k−1))` with
/// `e = F_d − F`, and the command is applied — held for one period on
/// [`StepPlant::Tf`], handed to the axis CPU on [`StepPlant::Joint`].
#[derive(Clone, Debug, PartialEq)]
pub struct StepScenario {
    /// The plant.
    pub plant: StepPlant,
    /// `K_se`, N/rad (Nemec & Zlajpah 1994: 350).
    pub stiffness: f64,
    /// `K_f`, rad/N (Nemec & Zlajpah 1994: 0.06).
    pub gain: f64,
    /// `ξ` (Nemec & Zlajpah 1994: 0.997).
    pub xi: f64,
    /// Force reference `F_d` after the step, N (> 0: the contact only pushes).
    pub force_ref: f64,
    /// Largest `|q_d|`, rad (the law's magnitude limit).
    pub max_command: f64,
    /// Largest `|q̇_d|`, rad/s (the law's rate limit).
    pub max_rate: f64,
    /// Simulated duration, ns (at least one main period).
    pub duration_ns: u64,
    /// Settling band of the metrics, fraction of `F_d` (0.02 for ±2 %).
    pub band: f64,
}

impl StepScenario {
    /// Nemec & Zlajpah's design point on its printed `G(z)`: K_se = 350 N/rad,
    /// K_f = 0.06 rad/N, ξ = 0.997, a 70 N step (the deburring force of
    /// §4), 3 s, ±2 % band. The limits (±100 rad, ±10⁴ rad/s) are wide
    /// enough never to act: with the printed `G(z)`'s DC gain of 0.046, 70 N
    /// needs `q_d` ≈ 4.3 rad, and the first step alone is `K_f F_d` = 4.2 rad.
    pub fn riko106() -> Self {
        Self {
            plant: StepPlant::Tf(TfPlant::riko106()),
            stiffness: 350.0,
            gain: 0.06,
            xi: 0.997,
            force_ref: 70.0,
            max_command: 100.0,
            max_rate: 1e4,
            duration_ns: 3_000_000_000,
            band: 0.02,
        }
    }
}

/// Trace and metrics of a [`StepScenario`].
#[derive(Clone, Debug, PartialEq)]
pub struct StepResult {
    /// One row per main tick, sampled at the tick before the law runs:
    /// `time_s`, `force_ref_n` (`F_d`), `force_n` (the measured, filtered
    /// force the law sees), `command_rad` (`q_d(k)` computed at the tick),
    /// `position_rad` (plant position: `y` of the `Tf` plant, the joint's
    /// `q`), `contact` (1.0 in contact at the tick, else 0.0).
    pub trace: Trace,
    /// Step metrics of `force_n` against `F_d` from 0.
    pub metrics: StepMetrics,
    /// Contact losses after the first contact, counted at every plant step
    /// (main period for `Tf`, fine step for `Joint`).
    pub contact_losses: usize,
    /// Largest `|force_n|` over the run, N.
    pub max_force: f64,
}

/// What a run of [`run_step_with`] may add to the loop at each main tick; the
/// defaults add nothing ([`NoHook`], what [`run_step`] uses).
pub trait StepHook {
    /// The force the law sees, from the force at the tick (a sensor model's
    /// noise, for example).
    fn measure(&mut self, _time_ns: u64, force: f64) -> f64 {
        force
    }

    /// The command applied to the plant, from the law's output `q_d` (an
    /// identification experiment's excitation, for example). The law's own
    /// state stays its output.
    fn command(&mut self, _time_ns: u64, q_d: f64) -> f64 {
        q_d
    }
}

/// A [`StepHook`] that changes nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoHook;

impl StepHook for NoHook {}

/// Trace column names of a [`StepResult`].
pub const STEP_COLUMNS: [&str; 6] = ["time_s", "force_ref_n", "force_n", "command_rad", "position_rad", "contact"];

/// Runs the scenario.
///
/// Errors: the scenario's own fields (block `"StepScenario"`: `stiffness`
/// and `force_ref` > 0, `band` in (0, 1), `duration_ns` ≥ one main period; a `Tf` plant with
/// `b0 ≠ 0`, field `plant.num`, since the law needs the output before it
/// computes the input), and those of the blocks it builds (`IncrementalPi`,
/// `Limiter`, `TimingConfig`, `Scheduler`, `JointPlant`, `AntiAlias`).
pub fn run_step(sc: &StepScenario) -> Result<StepResult, ConfigError> {
    run_step_with(sc, &mut NoHook)
}

/// [`run_step`] with a [`StepHook`] on the measured force and the applied
/// command; the trace's `force_n` and `command_rad` are the hooked values.
pub fn run_step_with(sc: &StepScenario, hook: &mut dyn StepHook) -> Result<StepResult, ConfigError> {
    CHECK.positive("stiffness", sc.stiffness)?;
    CHECK.positive("force_ref", sc.force_ref)?;
    CHECK.within("band", sc.band, Interval::open(0.0, 1.0))?;
    let main_ns = match &sc.plant {
        StepPlant::Tf(p) => p.period_ns(),
        StepPlant::Joint(j) => j.link.timing.main_period_ns,
    };
    if sc.duration_ns < main_ns {
        return Err(CHECK.error("duration_ns", sc.duration_ns as f64, Rule::AtLeast(main_ns as f64)));
    }
    let limits = OutputLimits {
        max: Vector1::new(sc.max_command),
        max_rate: Vector1::new(sc.max_rate),
        period: main_ns as f64 * 1e-9,
    };
    let pi = IncrementalPi::<f64, 1>::new(IncrementalPiConfig {
        gain: Vector1::new(sc.gain),
        xi: Vector1::new(sc.xi),
        limits,
    })?;
    let contact = Contact::new(ContactConfig { stiffness: sc.stiffness, position: 0.0 })?;
    let mut run = Run { pi, contact, trace: Trace::new(&STEP_COLUMNS), force_ref: sc.force_ref, hook };
    match &sc.plant {
        StepPlant::Tf(p) => {
            if !p.is_strictly_proper() {
                let b0 = p.tf().num[0];
                return Err(CHECK.error("plant.num", b0, Rule::Within(Interval::closed(0.0, 0.0))).at_axis(0));
            }
            run.tf(p.clone(), sc.duration_ns)
        }
        StepPlant::Joint(j) => run.joint(j, sc.duration_ns)?,
    }
    let t = run.trace.column("time_s").unwrap_or_default();
    let f = run.trace.column("force_n").unwrap_or_default();
    let spec = StepSpec { t0: 0.0, initial: 0.0, target: sc.force_ref, band: sc.band };
    // At least one row (duration ≥ one period) and a non-zero step: always Some.
    let metrics = step_metrics(t, f, &spec).ok_or(CHECK.error(
        "duration_ns",
        sc.duration_ns as f64,
        Rule::AtLeast(main_ns as f64),
    ))?;
    let max_force = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Ok(StepResult { metrics, contact_losses: run.contact.losses(), max_force, trace: run.trace })
}

struct Run<'h> {
    pi: IncrementalPi<f64, 1>,
    contact: Contact,
    trace: Trace,
    force_ref: f64,
    hook: &'h mut dyn StepHook,
}

impl Run<'_> {
    /// The law at one main tick: returns the applied command and records the row.
    fn main_tick(&mut self, t_ns: u64, force: f64, position: f64) -> f64 {
        let force = self.hook.measure(t_ns, force);
        let q_d = self.pi.step(&Vector1::new(self.force_ref - force))[0];
        let q_d = self.hook.command(t_ns, q_d);
        let contact = if self.contact.in_contact() { 1.0 } else { 0.0 };
        self.trace.push(&[t_ns as f64 * 1e-9, self.force_ref, force, q_d, position, contact]);
        q_d
    }

    fn tf(&mut self, mut plant: TfPlant, duration_ns: u64) {
        let period = plant.period_ns();
        let mut t = 0;
        while t < duration_ns {
            // Strictly proper: y(k) is known before u(k).
            let y = plant.output();
            let force = self.contact.update(y);
            let q_d = self.main_tick(t, force, y);
            plant.step(q_d);
            t += period;
        }
    }

    fn joint(&mut self, j: &SplitJoint, duration_ns: u64) -> Result<(), ConfigError> {
        let timing = j.link.timing;
        let sched = Scheduler::new(SchedulerConfig {
            plant_step_ns: j.plant_step_ns,
            axis_period_ns: timing.axis_period_ns,
            main_period_ns: timing.main_period_ns,
        })?;
        let mut link = AxisLink::<f64, 1, EXCHANGE_CAPACITY>::new(j.link)?;
        let mut joint = JointPlant::new(JointPlantConfig {
            params: j.params,
            step_ns: j.plant_step_ns,
            position_loop: PositionLoop::Sampled,
        })?;
        let mut aa = AntiAlias::new(j.antialias_pole, j.plant_step_ns)?;
        link.reset(0, &Vector1::new(0.0));
        joint.reset(0.0, 0.0);
        let mut force = self.contact.update(joint.position());
        for tick in sched.take_while(|t| t.time_ns < duration_ns) {
            if tick.main {
                let q_d = self.main_tick(tick.time_ns, aa.output(), joint.position());
                link.main_tick(tick.time_ns, &SetPoint::at_rest(Vector1::new(q_d)));
            }
            if tick.axis {
                let sp = link.axis_tick(tick.time_ns);
                joint.command(sp.position[0], sp.velocity[0]);
            }
            for _ in 0..tick.plant_steps {
                // The contact pushes back on the joint: joint force −F.
                joint.step(-force);
                let next = self.contact.update(joint.position());
                aa.step(force, next);
                force = next;
            }
        }
        Ok(())
    }
}
