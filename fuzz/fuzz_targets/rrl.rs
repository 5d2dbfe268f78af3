//! The RRL parser and checker of `forcectl run` under arbitrary text; the
//! claims are in `forcectl_fuzz::rrl`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| forcectl_fuzz::rrl::run(data));
