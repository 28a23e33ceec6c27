//! Gzip as a stream: the input (after a control byte) is compressed here, in one to
//! three gzip members, and `load_bytes_with` on the compressed bytes must give exactly
//! what it gives on the plain bytes: the same mesh, report and format, or an error
//! both times. So every parser runs on data arriving through the decompressor's
//! window (refills at arbitrary points), and mutations act on the mesh text, not on
//! deflate bits. Half the runs use tiny limits, so every limit is crossed mid-stream.
//!
//! Control byte: bits 0-2 the file name (its extension is the fallback hint), bit 3
//! tiny limits, bits 4-5 the number of members, bit 6 the compression level.
#![no_main]

use std::io::Write;

use cactus_mesh::{Limits, load_bytes_with};
use libfuzzer_sys::fuzz_target;

include!("common.rs");

/// Limits a few kilobytes of input can cross, each consistent with the others.
const TINY: Limits = Limits {
    max_vertices: 24,
    max_triangles: 40,
    max_face_corners: 6,
    max_line_bytes: 96,
    max_decompressed_bytes: 2500,
    max_expansion_ratio: 100,
    // About 20 vertices and 30 triangles: crossed before `max_vertices` on most meshes.
    memory_budget_bytes: 12_000,
};

/// `data` as gzip, one member per piece between `cuts`.
fn gzip(data: &[u8], cuts: &[usize], level: u32) -> Vec<u8> {
    let mut out = Vec::new();
    let mut start = 0;
    for &end in cuts.iter().chain([&data.len()]) {
        let mut enc = flate2::write::GzEncoder::new(&mut out, flate2::Compression::new(level));
        enc.write_all(&data[start..end]).expect("gzip into memory");
        enc.finish().expect("gzip into memory");
        start = end;
    }
    out
}

fuzz_target!(|data: &[u8]| {
    let Some((&ctl, plain)) = data.split_first() else {
        return;
    };
    let names = [
        "a.obj", "a.off", "a.ply", "a.stl", "noext", "a.obj", "a.ply", "a.stl",
    ];
    let name = names[(ctl & 7) as usize];
    let limits = if ctl & 8 != 0 {
        TINY
    } else {
        Limits::default()
    };
    let members = 1 + ((ctl >> 4) & 3) as usize % 3;
    let level = if ctl & 0x40 != 0 { 9 } else { 1 };
    // Member boundaries at fixed fractions of the data (anywhere, mid-line included).
    let cuts: Vec<usize> = (1..members).map(|k| plain.len() * k / members).collect();
    let gz = gzip(plain, &cuts, level);

    let from_gz = load_bytes_with(&format!("{name}.gz"), &gz, &limits);
    check_with(&from_gz, &limits);
    if let Ok(l) = &from_gz {
        assert!(l.gzipped);
    }
    if plain.starts_with(&[0x1f, 0x8b]) {
        // Gzip inside gzip: the plain bytes would be decompressed once more.
        return;
    }
    let from_plain = load_bytes_with(name, plain, &limits);
    match (&from_plain, &from_gz) {
        (Ok(p), Ok(g)) => {
            assert_eq!(p.format, g.format, "format");
            assert_eq!(p.mesh, g.mesh, "mesh");
            assert_eq!(p.report, g.report, "report");
        }
        (Err(_), Err(_)) => {}
        _ => panic!(
            "plain and gzip differ ({members} members):\nplain: {:?}\ngzip:  {:?}",
            from_plain
                .as_ref()
                .map(|l| (l.format, l.mesh.positions.len())),
            from_gz.as_ref().map(|l| (l.format, l.mesh.positions.len())),
        ),
    }
});
