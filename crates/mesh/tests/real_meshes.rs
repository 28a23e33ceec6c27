//! Every mesh of the real-mesh corpus (`CACTUS_MESHES`, default `../shared/meshes`) loads
//! with the counts listed in its `stats.jsonl`. The corpus suite: skipped with one line
//! without the corpus (the demo and broken-file tests cover the parsers then).

mod common;

use std::path::{Path, PathBuf};

/// One line of stats.jsonl (fields we compare).
struct Stats {
    path: PathBuf,
    vertices: usize,
    faces: usize,
    edges: usize,
    boundary_edges: usize,
    boundary_loops: usize,
    components: usize,
    nonmanifold_edges: usize,
    nonmanifold_vertices: usize,
    unreferenced: usize,
    inconsistent: usize,
    euler: i64,
}

fn stats(meshes: &Path) -> Vec<Stats> {
    let text = std::fs::read_to_string(meshes.join("stats.jsonl"))
        .expect("shared/meshes/stats.jsonl is readable");
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("valid json line");
            let u = |k: &str| v[k].as_u64().unwrap_or_else(|| panic!("{k} in {l}")) as usize;
            let rel = v["path"]
                .as_str()
                .expect("path")
                .trim_start_matches("meshes/");
            Stats {
                path: meshes.join(rel),
                vertices: u("n_vertices"),
                faces: u("n_faces"),
                edges: u("n_edges"),
                boundary_edges: u("boundary_edges"),
                boundary_loops: u("boundary_loops"),
                components: u("components"),
                nonmanifold_edges: u("nonmanifold_edges"),
                nonmanifold_vertices: u("nonmanifold_vertices"),
                unreferenced: u("unreferenced_vertices"),
                inconsistent: u("inconsistent_orientation_edges"),
                euler: v["euler_char"].as_i64().expect("euler_char"),
            }
        })
        .collect()
}

fn check(s: &Stats) {
    let l = cactus_mesh::load_path(&s.path).unwrap_or_else(|e| panic!("{}: {e}", s.path.display()));
    let r = &l.report;
    let name = s.path.display();
    assert_eq!(l.mesh.positions.len(), s.vertices, "{name}: vertices");
    assert_eq!(l.mesh.triangles.len(), s.faces, "{name}: faces");
    assert_eq!(r.vertices, s.vertices, "{name}: report vertices");
    assert_eq!(r.faces, s.faces, "{name}: report faces");
    assert_eq!(r.edges, s.edges, "{name}: edges");
    assert_eq!(r.boundary_edges, s.boundary_edges, "{name}: boundary edges");
    assert_eq!(r.boundary_loops, s.boundary_loops, "{name}: boundary loops");
    assert_eq!(r.components, s.components, "{name}: components");
    assert_eq!(
        r.nonmanifold_edges, s.nonmanifold_edges,
        "{name}: non-manifold edges"
    );
    assert_eq!(
        r.nonmanifold_vertices, s.nonmanifold_vertices,
        "{name}: non-manifold vertices"
    );
    assert_eq!(
        r.unreferenced_vertices, s.unreferenced,
        "{name}: unreferenced"
    );
    assert_eq!(
        r.inconsistent_orientation_edges, s.inconsistent,
        "{name}: inconsistent edges"
    );
    assert_eq!(
        r.euler_characteristic, s.euler,
        "{name}: Euler characteristic"
    );
    assert_eq!(
        r.repairs.total(),
        0,
        "{name}: clean meshes need no repair: {:?}",
        r.repairs
    );
    let ext = s.path.to_string_lossy().to_string();
    assert_eq!(l.gzipped, ext.ends_with(".gz"), "{name}: gzipped flag");
    let expected_format = cactus_mesh::Format::from_file_name(&ext).expect("known extension");
    assert_eq!(l.format, expected_format, "{name}: format");
}

#[test]
fn every_shared_mesh_loads_with_the_listed_counts() {
    let Some(meshes) = common::corpus() else {
        return;
    };
    let all = stats(&meshes);
    assert!(all.len() >= 17, "stats.jsonl lists {} meshes", all.len());
    for s in &all {
        check(s);
    }
}

#[test]
fn stats_cover_every_mesh_file() {
    let Some(meshes) = common::corpus() else {
        return;
    };
    let listed: Vec<PathBuf> = stats(&meshes).into_iter().map(|s| s.path).collect();
    for dir in ["real", "ladder"] {
        for entry in std::fs::read_dir(meshes.join(dir)).expect("mesh dir") {
            let p = entry.expect("entry").path();
            if cactus_mesh::Format::from_file_name(&p.to_string_lossy()).is_some() {
                assert!(listed.contains(&p), "{} is not in stats.jsonl", p.display());
            }
        }
    }
}

#[test]
fn knight_selection_matches_its_vertex_count() {
    let Some(meshes) = common::corpus() else {
        return;
    };
    // decimated-knight-selection.dmat: header "cols rows", then one group id per vertex.
    let dmat = std::fs::read_to_string(meshes.join("real/decimated-knight-selection.dmat"))
        .expect("dmat readable");
    let mut it = dmat.split_whitespace();
    let cols: usize = it.next().and_then(|t| t.parse().ok()).expect("cols");
    let rows: usize = it.next().and_then(|t| t.parse().ok()).expect("rows");
    let l =
        cactus_mesh::load_path(&meshes.join("real/decimated-knight.off")).expect("knight loads");
    assert_eq!(cols * rows, l.mesh.positions.len());
}
