//! libFuzzer entry point; the body (and what it checks) is `envlight_fuzz::c_boundary`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| envlight_fuzz::c_boundary::run(data));
