//! libFuzzer entry point; the body (and what it checks) is `envlight_fuzz::model_shipped`.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| envlight_fuzz::model_shipped::run(data));
