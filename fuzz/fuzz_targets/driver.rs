#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| sphi_fuzz::driver::check(data));
