//! Fuzzes the off parser through `load_bytes_as(Format::Off, ..)`.
#![no_main]

use libfuzzer_sys::fuzz_target;

include!("common.rs");

fuzz_target!(|data: &[u8]| {
    check(cactus_mesh::load_bytes_as(cactus_mesh::Format::Off, data));
});
