//! Arbitrary bits into every optical primitive; its body is in `tests/harness`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| translucent_fuzz_harness::primitives(data));
