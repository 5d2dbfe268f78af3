//! The task tick under arbitrary configurations, inputs and program
//! commands; the claims are in `forcectl_fuzz::task_tick`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| forcectl_fuzz::task_tick::run(data));
