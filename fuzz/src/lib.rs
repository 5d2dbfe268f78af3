//! The input decoding and the claims of forcectl's fuzz targets.
//!
//! One piece of code serves two drivers: the libFuzzer targets of this crate
//! (`fuzz_targets/*.rs`, run with `cargo +nightly fuzz run <target>`) and the
//! bounded property tests of the main workspace
//! (`tests/reliability_fuzz_props.rs`, run by plain `cargo test`), which
//! include this file with `#[path]` and feed the same `run` functions with
//! random bytes. Every `run` decodes its bytes with [`arbitrary`] into a
//! configuration (valid or not) and a sequence of calls, and panics when a
//! claim does not hold; a panic from the core itself fails the same way.
//!
//! - [`main_tick`]: conditioning → law → adaptation → guard → timing, the
//!   whole main tick with the main → axis exchange;
//! - [`phase`]: the task phase machine;
//! - [`task_tick`]: the task tick, the main tick with the phases between
//!   routing and law;
//! - [`rrl`]: the RRL parser and checker of `forcectl run`;
//! - [`link`]: the robot-link decoders of `forcectl drive` (KUKA RSI, ABB
//!   EGM, ATI Net F/T).
//!
//! [`decode`] holds the value distributions both share.

pub mod decode;
pub mod link;
pub mod main_tick;
pub mod phase;
pub mod rrl;
pub mod task_tick;
