//! Fuzzes format detection and gzip: `load_bytes` with a name whose extension comes
//! from the first byte (so the extension hint is exercised too).
#![no_main]

use libfuzzer_sys::fuzz_target;

include!("common.rs");

fuzz_target!(|data: &[u8]| {
    let names = ["a.obj", "a.off", "a.ply", "a.stl", "a.ply.gz", "noext", "a.obj.gz", "a.xyz"];
    let (name, rest) = match data.split_first() {
        Some((&b, rest)) => (names[b as usize % names.len()], rest),
        None => ("", data),
    };
    check(cactus_mesh::load_bytes(name, rest));
});
