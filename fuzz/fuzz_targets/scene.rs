//! The scene-blob target; its body and its description are in `tests/harness`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| translucent_fuzz_harness::scene(data));
