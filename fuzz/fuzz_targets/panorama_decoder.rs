//! libFuzzer entry point; the body (and what it checks) is `envlight_fuzz::panorama_decoder`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| envlight_fuzz::panorama_decoder::run(data));
