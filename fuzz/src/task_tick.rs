//! The `task_tick` target: the core's task tick (`TaskController`:
//! conditioning → FSEL routing → the phases of the contact normal → the law
//! at the phase's gain scale → eq. 1 combination → guard) under arbitrary
//! configurations, inputs and program commands.
//!
//! # What is driven
//!
//! The configurations of the `main_tick` target (conditioner, selection,
//! guard, the four laws) and of the `phase` target (the phases), a normal
//! axis and sign (valid, or wild in wild mode), `N = 1` or `N = 6`, `f32`
//! or `f64`; then main ticks whose inputs come from the closed loop of the
//! `main_tick` target (an ideal position loop pressing on a spring per
//! axis, with noise and occasional wild entries) or are arbitrary, each
//! with an optional program command (approach, depart, abort), and now and
//! then a cleared force stop.
//!
//! # Claims checked after every tick
//!
//! 1. Nothing panics; the command, the routed force and the law's output
//!    are finite.
//! 2. On a force axis the command moves by at most `max_speed · T` per tick
//!    (the guard), whatever the phase.
//! 3. The law is frozen (its output unchanged) on every tick whose phase
//!    does not put it in charge (gain scale 0).
//! 4. A faulted sensor sample holds the whole command.
//! 5. A force stop leaves the phases in `Idle` (the tick aborts them).
//! 6. On a tick without any fault and with a finite path, a position axis
//!    commands the path (eq. 1).

use core::fmt::Debug;

use forcectl::adapt::Adaptive;
use forcectl::controller::{ControllerInput, Fault, TaskController, TaskControllerConfig, TaskInput};
use forcectl::{GuardFault, IncrementalPi, OuterLaw, Phase, PhaseCommand, Scalar, ScaledLaw};
use nalgebra::SVector;

use super::decode::{Source, epsilon_of_size, tiny_of_size};
use super::main_tick::{Setup, built, decode, vector};

/// Ticks after which a run stops even if input is left.
pub const MAX_TICKS: usize = 4096;

/// Runs one fuzz input; panics when a claim fails.
pub fn run(data: &[u8]) {
    let mut s = Source::new(data);
    let sel = s.byte();
    match (sel & 1 == 1, sel & 2 == 2) {
        (false, false) => run_typed::<f64, 1>(&mut s, sel >> 2),
        (false, true) => run_typed::<f64, 6>(&mut s, sel >> 2),
        (true, false) => run_typed::<f32, 1>(&mut s, sel >> 2),
        (true, true) => run_typed::<f32, 6>(&mut s, sel >> 2),
    }
}

fn run_typed<T: Scalar + Debug, const N: usize>(s: &mut Source, kind: u8) {
    let setup = decode::<T, N>(s);
    let w = setup.wild || s.rarely(32);
    let phases = super::phase::decode::<T>(s, w);
    // A force axis of the selection as the normal (the first, or any axis
    // when wild or when there is none: the controller must refuse it).
    let force_axes: Vec<usize> = (0..N).filter(|&i| setup.ctl.selection.is_force(i)).collect();
    let normal = match force_axes.first() {
        Some(&i) if !(w && s.rarely(64)) => i,
        _ => usize::from(s.byte()) % (N + 1),
    };
    let valid_normal = force_axes.contains(&normal);
    let normal_sign = if w && s.rarely(64) {
        s.wild()
    } else if s.chance(128) {
        1.0
    } else {
        -1.0
    };
    let cfg = TaskControllerConfig { controller: setup.ctl, phases, normal, normal_sign: T::of(normal_sign) };
    let wild = w || !valid_normal;
    match kind % 4 {
        0 => {
            let Some(law) = built(OuterLaw::new(setup.outer), setup.wild) else { return };
            let Some(law) = built(Adaptive::new(law, setup.estimator, setup.gain), setup.wild) else { return };
            drive(s, &setup, built(TaskController::new(cfg, law), wild));
        }
        1 => {
            let Some(law) = built(IncrementalPi::new(setup.pi), setup.wild) else { return };
            let Some(law) = built(Adaptive::new(law, setup.estimator, setup.gain), setup.wild) else { return };
            drive(s, &setup, built(TaskController::new(cfg, law), wild));
        }
        2 => {
            let Some(law) = built(OuterLaw::new(setup.outer), setup.wild) else { return };
            drive(s, &setup, built(TaskController::new(cfg, law), wild));
        }
        _ => {
            let Some(law) = built(IncrementalPi::new(setup.pi), setup.wild) else { return };
            drive(s, &setup, built(TaskController::new(cfg, law), wild));
        }
    }
}

fn drive<T: Scalar + Debug, L: ScaledLaw<T, N> + Debug, const N: usize>(
    s: &mut Source,
    setup: &Setup<T, N>,
    task: Option<TaskController<T, L, N, N>>,
) {
    let Some(mut task) = task else { return };
    let eps = epsilon_of_size(core::mem::size_of::<T>());
    let tiny = tiny_of_size(core::mem::size_of::<T>());
    let env = &setup.env;
    let selection = setup.ctl.selection;
    let max_step: [f64; N] =
        core::array::from_fn(|i| setup.ctl.guard.max_speed[i].to_f64() * setup.ctl.guard.period.to_f64());
    let mut prev = SVector::<T, N>::zeros();
    for tick in 0..MAX_TICKS {
        if s.is_empty() {
            break;
        }
        if s.rarely(4) {
            task.controller_mut().clear_fault();
        }
        let command = match s.byte() {
            0..=7 => Some(PhaseCommand::Approach),
            8..=9 => Some(PhaseCommand::Depart),
            10 => Some(PhaseCommand::Abort),
            _ if tick == 0 => Some(PhaseCommand::Approach),
            _ => None,
        };
        let arbitrary = s.rarely(16);
        let x: [f64; N] = core::array::from_fn(|i| prev[i].to_f64());
        let raw: [f64; N] = s.array(|s, i| {
            if arbitrary { s.wild() } else { env.stiffness * (x[i] - env.contact[i]).max(0.0) + s.signal(env.noise, 2) }
        });
        let path: [f64; N] = s.array(|s, i| if arbitrary { s.wild() } else { env.path[i] });
        let sample = ControllerInput {
            raw: vector(raw),
            gravity: vector(s.array(|s, _| if arbitrary { s.wild() } else { 0.0 })),
            force_ref: vector(s.array(|s, i| if arbitrary { s.wild() } else { env.force_ref[i] })),
            path: vector(path),
            position: vector(s.array(|s, i| if arbitrary { s.wild() } else { x[i] + s.signal(1e-4, 2) })),
            velocity: vector(s.array(|s, _| if arbitrary { s.wild() } else { s.signal(0.1, 2) })),
        };
        let sequence = s.chance(64).then(|| u32::from(s.byte() % 4));
        let law_before = *task.controller().law().output();
        let out = task.step(&TaskInput { sample, sequence, command }, &mut ());

        // 1. Finite outputs.
        for i in 0..N {
            assert!(out.command[i].finite(), "tick {tick}: command {:?}", out.command);
            assert!(out.force[i].finite(), "tick {tick}: force {:?}", out.force);
            assert!(out.law[i].finite(), "tick {tick}: law {:?}", out.law);
        }
        // 2. The guard's speed on force axes.
        for i in 0..N {
            if selection.is_force(i) {
                let d = (out.command[i].to_f64() - prev[i].to_f64()).abs();
                let bound = max_step[i] * (1.0 + 8.0 * eps) + 4.0 * eps * prev[i].to_f64().abs() + tiny;
                assert!(d <= bound, "tick {tick}, axis {i}: the command moved {d} > {bound}");
            }
        }
        // 3. Frozen out of charge.
        if out.phase.gain_scale == T::zero() {
            assert_eq!(out.law, law_before, "tick {tick}: the law moved in {:?}", out.phase.phase);
        }
        // 4. A faulted sample holds the command.
        if matches!(out.fault, Some(Fault::Sensor(_))) {
            assert_eq!(out.command, prev, "tick {tick}: the command moved on a faulted sample");
        }
        // 5. A force stop aborts the phases.
        if matches!(out.fault, Some(Fault::Guard(GuardFault::ForceLimit { .. }))) {
            assert_eq!(task.phase(), Phase::Idle, "tick {tick}: phases not aborted by the force stop");
        }
        // 6. Eq. 1 on position axes.
        if out.fault.is_none() && task.controller().guard().latched().is_none() {
            for i in 0..N {
                if !selection.is_force(i) && path[i].is_finite() && T::of(path[i]).finite() {
                    assert_eq!(out.command[i], T::of(path[i]), "tick {tick}, axis {i}: not the path");
                }
            }
        }
        prev = out.command;
    }
}
