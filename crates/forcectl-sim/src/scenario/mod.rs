//! Scenarios: the papers' experiments, each returning a trace and metrics.
//!
//! - [`step`]: a force step on one joint under the incremental PI of Nemec & Zlajpah 1994
//!   eq. 9, on Nemec & Zlajpah's `G(z)` or on the joint model under the split timing.
//! - [`adaptive`]: the core's composed controller with a fixed or adaptive
//!   gain (Nemec & Zlajpah 1994 §2.3) on either plant while the contact stiffness changes.
//! - [`excite`]: the identification experiment: a PRBS on the command in
//!   contact, with the force sensor's noise, for [`crate::identify`].
//! - [`delay`]: the effective delay of the split timing (Nemec & Zlajpah 1994 §3),
//!   measured from a main-loop set-point step to the axis set-point.
//! - [`critical`]: the root-locus design checked in the time domain, a fixed
//!   gain just below and above the computed critical gain.
//! - [`deburr`]: Nemec & Zlajpah 1994 §4's deburring cell: the RIKO-like arm under the
//!   split timing, the wrist sensor, the irregular edge, Fig. 9's numbers.
//! - [`multijoint`]: Nemec & Zlajpah 1994 §2.2's force loop designed for one
//!   joint and closed on the whole arm (eq. 13–15).
//! - [`stiffness`]: the stiffness experiments of Nemec & Zlajpah 1994 Fig. 5–6 on that
//!   engine: a rise, a fall and a sweep from 0.1 to 10 times nominal.
//! - [`task`]: the contact task of Pérez-Ubeda et al. 2020 §5.3 (approach, impact, force
//!   tracking along a path, depart) on a simulated robot cell, driven by the
//!   core's phase machine and outer law.
//! - [`ur3`]: Pérez-Ubeda et al.'s experiments on that runner and the simulated UR3:
//!   the inner loops (§6.1), the outer loops and the prioritization matrix
//!   (§6.2, Tables 6–7), polishing with and without force control (§6.3,
//!   Table 8), and the paper's printed numbers.

pub mod adaptive;
pub mod critical;
pub mod deburr;
pub mod delay;
pub mod excite;
pub mod faults;
pub mod multijoint;
pub mod step;
pub mod stiffness;
pub mod task;
pub mod ur3;

pub use adaptive::{
    ADAPTIVE_COLUMNS, AdaptiveResult, AdaptiveScenario, ChangeMode, ControllerLimits, GainMode, Handover, LoopDesign,
    MainTickView, MainTiming, NOMINAL_STIFFNESS, Perturbation, ReferenceStep, Riko106Plant, Sample, StiffnessChange,
    Unperturbed, design_tf, run_adaptive, run_adaptive_with,
};
pub use step::{
    NoHook, STEP_COLUMNS, SplitJoint, StepHook, StepPlant, StepResult, StepScenario, run_step, run_step_with,
};
pub use stiffness::{ChangeOutcome, Experiment, LoopPoint, RiseOutcome, SweepRow, TestStep};
