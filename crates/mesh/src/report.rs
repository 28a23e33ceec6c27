//! The validation report shown after loading a mesh.

use serde::Serialize;

/// What was repaired while loading. Repairs never renumber vertices.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Repairs {
    /// Triangles dropped for a repeated index or zero area.
    pub degenerate_faces_dropped: usize,
    /// Triangles dropped because an earlier triangle has the same three vertices
    /// (in either orientation).
    pub duplicate_faces_dropped: usize,
    /// Faces with fewer than 3 corners (points, lines) skipped while parsing.
    pub short_faces_dropped: usize,
    /// Triangles whose winding was reversed to agree with their neighbours.
    pub faces_flipped: usize,
}

impl Repairs {
    /// Total number of repaired items.
    pub fn total(&self) -> usize {
        self.degenerate_faces_dropped
            + self.duplicate_faces_dropped
            + self.short_faces_dropped
            + self.faces_flipped
    }
}

/// Counts and problems of a loaded mesh (after repair).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Report {
    /// Vertices, including unreferenced ones (`positions.len()`).
    pub vertices: usize,
    /// Triangles after triangulation and repair (`triangles.len()`).
    pub faces: usize,
    /// Triangles before repair (after fan triangulation of polygons).
    pub faces_in_file: usize,
    /// Undirected edges.
    pub edges: usize,
    /// Edges used by exactly one triangle.
    pub boundary_edges: usize,
    /// Connected curves of boundary edges (holes): components of the graph of
    /// boundary edges.
    pub boundary_loops: usize,
    /// Connected components of referenced vertices (through triangles).
    pub components: usize,
    /// `V - E + F` over referenced vertices (2 for a closed genus-0 surface).
    pub euler_characteristic: i64,
    /// Edges shared by three or more triangles.
    pub nonmanifold_edges: usize,
    /// Vertices whose triangles form more than one fan, walking around the vertex
    /// through edges shared by exactly two triangles (so vertices on a non-manifold
    /// edge count too).
    pub nonmanifold_vertices: usize,
    /// Vertices used by no triangle: kept in place, left out of the solve.
    pub unreferenced_vertices: usize,
    /// Patches (faces connected through manifold edges) with no consistent orientation.
    pub non_orientable_components: usize,
    /// Manifold edges whose two faces disagreed in orientation before repair.
    pub inconsistent_orientation_edges: usize,
    /// Polygons with more than 3 corners that were fan-triangulated.
    pub polygons_triangulated: usize,
    /// Corners merged because they had bit-identical coordinates (STL).
    pub vertices_welded: usize,
    /// What was repaired.
    pub repairs: Repairs,
    /// Every non-fatal problem, one sentence each.
    pub warnings: Vec<String>,
}

impl Report {
    /// Human-readable lines for the editor: counts first, then repairs, then warnings.
    pub fn summary_lines(&self) -> Vec<String> {
        let mut lines = vec![format!(
            "{} vertices, {} triangles, {} edges",
            self.vertices, self.faces, self.edges
        )];
        let closed = if self.boundary_loops == 0 {
            "closed".to_string()
        } else {
            format!("{} boundary loops", self.boundary_loops)
        };
        let manifold = if self.nonmanifold_edges == 0 && self.nonmanifold_vertices == 0 {
            "manifold".to_string()
        } else {
            format!(
                "non-manifold: {} edges, {} vertices",
                self.nonmanifold_edges, self.nonmanifold_vertices
            )
        };
        lines.push(format!(
            "{} components, {closed}, {manifold}, Euler characteristic {}",
            self.components, self.euler_characteristic
        ));
        if self.polygons_triangulated > 0 {
            lines.push(format!(
                "{} polygons triangulated",
                self.polygons_triangulated
            ));
        }
        if self.vertices_welded > 0 {
            lines.push(format!(
                "{} coincident corners welded",
                self.vertices_welded
            ));
        }
        let r = &self.repairs;
        for (n, what) in [
            (r.degenerate_faces_dropped, "degenerate triangles dropped"),
            (r.duplicate_faces_dropped, "duplicate triangles dropped"),
            (
                r.short_faces_dropped,
                "faces with fewer than 3 corners skipped",
            ),
            (
                r.faces_flipped,
                "triangles flipped to a consistent orientation",
            ),
        ] {
            if n > 0 {
                lines.push(format!("repaired: {n} {what}"));
            }
        }
        if r.total() == 0 {
            lines.push("no repairs needed".into());
        }
        for w in &self.warnings {
            lines.push(format!("warning: {w}"));
        }
        lines
    }
}
