//! # forcectl-firmware — the task tick on a Cortex-M4F
//!
//! The core crate [`forcectl`] compiled for `thumbv7em-none-eabihf` and run,
//! in `f32`, against a plant compiled into the firmware: the core's task
//! tick ([`forcectl::TaskController`]) takes one joint through a contact
//! task — approach, impact, tracking, contact lost and found again, depart
//! (Pérez-Ubeda et al. 2020 §5.3) — with Nemec & Zlajpah's adaptive force
//! loop in contact (the incremental PI of eq. 9 behind the model-reference
//! adaptive gain `K_f = K_0 / K̂_se` of §2.3), on the printed reduced `G(z)`
//! of §2.1, pressing on a contact whose stiffness rises from 350 to
//! 1400 N/rad mid-run and which later recedes.
//!
//! This library is `#![no_std]` and allocation-free, so that the very same
//! [`scenario`] runs on the host (the reference run, in `f32` and `f64`) and
//! on the target, whose binary (`src/main.rs`) only loops over it and prints
//! one [`scenario::Record`] per tick over semihosting. The test
//! `tests/qemu.rs` builds the firmware, runs it under
//! `qemu-system-arm -machine mps2-an386` and compares the two traces.
//!
//! - [`plant`]: the fixture — Nemec & Zlajpah's `G(z)` and a unilateral contact;
//! - [`scenario`]: the controller, the joint's interface, the closed loop,
//!   the task program and the per-tick record.

#![no_std]
#![forbid(unsafe_code)]

pub mod plant;
pub mod scenario;
