//! The ATI Net F/T RDT record and request decoders of `forcectl drive` under arbitrary packets; the claims are in
//! `forcectl_fuzz::link`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| forcectl_fuzz::link::netft(data));
