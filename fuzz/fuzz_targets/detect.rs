//! Fuzzes format detection and gzip: `load_bytes` with a name whose extension comes
//! from the first byte (so the extension hint is exercised too). Gzip input of every
//! format is among the seeds; `gz` compresses whatever it is given instead.
#![no_main]

use libfuzzer_sys::fuzz_target;

include!("common.rs");

fuzz_target!(|data: &[u8]| {
    let names = [
        "a.obj", "a.off", "a.ply", "a.stl", "a.ply.gz", "noext", "a.obj.gz", "a.xyz",
    ];
    let (name, rest) = match data.split_first() {
        Some((&b, rest)) => (names[b as usize % names.len()], rest),
        None => ("", data),
    };
    let result = cactus_mesh::load_bytes(name, rest);
    if let Ok(loaded) = &result {
        assert_eq!(loaded.gzipped, rest.starts_with(&[0x1f, 0x8b]));
    }
    check(result);
});
