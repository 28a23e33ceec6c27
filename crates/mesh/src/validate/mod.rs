//! Validation and repair of a parsed mesh into a [`Report`].
//!
//! Repairs (never renumbering vertices): degenerate triangles dropped, duplicate
//! triangles dropped, orientation made consistent. Then the topology is measured.

mod components;
mod degenerate;
mod duplicate;
mod edges;
mod orient;
mod union_find;

pub use components::referenced_mask;
pub use degenerate::{ZERO_AREA_REL, is_degenerate};

use crate::TriMesh;
use crate::error::MeshError;
use crate::report::{Repairs, Report};

/// Repairs `mesh` in place and reports on it.
///
/// Drops degenerate triangles (repeated index or zero area, see [`is_degenerate`]) and
/// later duplicates of a triangle, flips faces to a consistent orientation per
/// orientable patch, and counts boundary loops, components, non-manifold edges and
/// vertices and unreferenced vertices. Positions and vertex numbering are untouched.
///
/// Errors: [`MeshError::NoTriangles`] when no triangle is left;
/// [`MeshError::InvalidInput`] when an index is out of range or a coordinate is not
/// finite (parsers already guarantee both).
pub fn validate_and_repair(mesh: &mut TriMesh) -> Result<Report, MeshError> {
    let n = mesh.positions.len();
    if let Some(v) = mesh
        .positions
        .iter()
        .position(|p| !p.iter().all(|c| c.is_finite()))
    {
        return Err(MeshError::InvalidInput {
            msg: format!("vertex {v} has a NaN or infinite coordinate"),
        });
    }
    if let Some(t) = mesh
        .triangles
        .iter()
        .position(|t| t.iter().any(|&i| i as usize >= n))
    {
        return Err(MeshError::InvalidInput {
            msg: format!("triangle {t} has an index >= {n}"),
        });
    }
    let faces_in = mesh.triangles.len();
    let degenerate = degenerate::drop_degenerate(&mesh.positions, &mut mesh.triangles);
    // Duplicates share their edges, so the edge pass finds them; only then is the
    // (linear) duplicate pass run and the edges rebuilt.
    let mut e = edges::build(n, &mesh.triangles);
    let mut duplicate = 0;
    if e.has_duplicates {
        duplicate = duplicate::drop_duplicates(n, &mut mesh.triangles);
        e = edges::build(n, &mesh.triangles);
    }
    if mesh.triangles.is_empty() {
        return Err(MeshError::NoTriangles {
            detail: if faces_in == 0 {
                format!("the file has {n} vertices and no faces")
            } else {
                format!("all {faces_in} triangles are degenerate or duplicates")
            },
        });
    }
    let inconsistent_edges = e.inconsistent_edges;
    // With every manifold edge consistent, every patch is oriented and orientable.
    let o = if inconsistent_edges > 0 {
        orient::orient(&mut mesh.triangles, &e.twin)
    } else {
        orient::Orientation {
            flipped: 0,
            non_orientable: 0,
        }
    };
    drop(e.twin);
    let referenced = referenced_mask(mesh);
    let unreferenced = referenced.iter().filter(|&&r| !r).count();
    let closed = e.boundary_edges == 0 && e.nonmanifold_edges == 0;
    let comps = components::components(&mesh.positions, &mesh.triangles, &referenced, closed);
    let mut warnings = Vec::new();
    if unreferenced > 0 {
        warnings.push(format!(
            "{unreferenced} vertices are used by no triangle; they are kept but left out of the solve"
        ));
    }
    if e.nonmanifold_edges > 0 || e.nonmanifold_vertices > 0 {
        warnings.push(format!(
            "mesh is non-manifold ({} edges with 3+ faces, {} vertices with separate fans)",
            e.nonmanifold_edges, e.nonmanifold_vertices
        ));
    }
    if o.non_orientable > 0 {
        warnings.push(format!(
            "{} patches are not orientable; their orientation is left partly inconsistent",
            o.non_orientable
        ));
    }
    if comps.inward > 0 {
        warnings.push(format!(
            "{} closed components enclose negative volume (faces point inward)",
            comps.inward
        ));
    }
    let euler = n as i64 - unreferenced as i64 - e.edge_count as i64 + mesh.triangles.len() as i64;
    Ok(Report {
        vertices: n,
        faces: mesh.triangles.len(),
        faces_in_file: faces_in,
        edges: e.edge_count,
        boundary_edges: e.boundary_edges,
        boundary_loops: e.boundary_loops,
        components: comps.count,
        euler_characteristic: euler,
        nonmanifold_edges: e.nonmanifold_edges,
        nonmanifold_vertices: e.nonmanifold_vertices,
        unreferenced_vertices: unreferenced,
        non_orientable_components: o.non_orientable,
        inconsistent_orientation_edges: inconsistent_edges,
        polygons_triangulated: 0,
        vertices_welded: 0,
        repairs: Repairs {
            degenerate_faces_dropped: degenerate,
            duplicate_faces_dropped: duplicate,
            short_faces_dropped: 0,
            faces_flipped: o.flipped,
        },
        warnings,
    })
}
