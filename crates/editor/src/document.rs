//! The mesh being edited: rest shape, current shape, colours and lazily built
//! acceleration structures.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use cactus_mesh::TriMesh;

static NEXT_MESH_ID: AtomicU64 = AtomicU64::new(1);

/// Colour of a free vertex (gamma RGBA).
pub const FREE_COLOR: [u8; 4] = [176, 196, 160, 255];

/// A loaded mesh and its editing state.
///
/// `rest_pos` is the undeformed shape (f64, model units); `cur_pos` is the current
/// deformed shape in the same space. `cur_pos_f32` is the GPU/picking copy of `cur_pos`,
/// shared with the paint callback through an `Arc` and versioned by
/// [`Self::positions_version`].
pub struct Document {
    /// Display name (file name or demo name).
    pub name: String,
    /// Rest positions, n × 3, model units.
    pub rest_pos: Vec<[f64; 3]>,
    /// Current positions, n × 3, model units.
    pub cur_pos: Vec<[f64; 3]>,
    /// Triangles, m × 3 indices into the positions.
    pub triangles: Arc<Vec<[u32; 3]>>,
    /// Human-readable validation report lines shown when the mesh loads.
    pub report_lines: Vec<String>,
    mesh_id: u64,
    cur_pos_f32: Arc<Vec<[f32; 3]>>,
    positions_version: u64,
    colors: Arc<Vec<[u8; 4]>>,
    colors_version: u64,
    bvh: Option<(u64, cactus_pick::Bvh)>,
    /// A shared copy of `cur_pos` for undo steps, tagged with the positions version it
    /// was taken at.
    pose_cache: Option<(u64, Arc<Vec<[f64; 3]>>)>,
}

impl Document {
    /// Wraps a mesh; the current shape starts at rest.
    pub fn new(name: impl Into<String>, mesh: TriMesh, report_lines: Vec<String>) -> Self {
        let n = mesh.positions.len();
        let cur_pos_f32 = Arc::new(to_f32(&mesh.positions));
        Self {
            name: name.into(),
            cur_pos: mesh.positions.clone(),
            rest_pos: mesh.positions,
            triangles: Arc::new(mesh.triangles),
            report_lines,
            mesh_id: NEXT_MESH_ID.fetch_add(1, Ordering::Relaxed),
            cur_pos_f32,
            positions_version: 1,
            colors: Arc::new(vec![FREE_COLOR; n]),
            colors_version: 1,
            bvh: None,
            pose_cache: None,
        }
    }

    /// Number of vertices n.
    pub fn vertex_count(&self) -> usize {
        self.rest_pos.len()
    }

    /// Number of triangles m.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// A process-unique id of this mesh's topology: changes when a new mesh loads.
    pub fn mesh_id(&self) -> u64 {
        self.mesh_id
    }

    /// The current positions as f32 (n × 3), shared with the renderer.
    pub fn cur_pos_f32(&self) -> &Arc<Vec<[f32; 3]>> {
        &self.cur_pos_f32
    }

    /// Increases whenever `cur_pos` changes.
    pub fn positions_version(&self) -> u64 {
        self.positions_version
    }

    /// Vertex colours (n × RGBA8), shared with the renderer.
    pub fn colors(&self) -> &Arc<Vec<[u8; 4]>> {
        &self.colors
    }

    /// Increases whenever the colours change.
    pub fn colors_version(&self) -> u64 {
        self.colors_version
    }

    /// Makes the current shape the rest shape (apply as rest): what the solver deforms
    /// from now on.
    pub fn make_current_the_rest(&mut self) {
        self.rest_pos.clone_from(&self.cur_pos);
    }

    /// Call after writing `cur_pos`: refreshes the f32 copy and bumps the version.
    pub fn positions_changed(&mut self) {
        let f32s = Arc::make_mut(&mut self.cur_pos_f32);
        f32s.clear();
        f32s.extend(self.cur_pos.iter().map(|p| p.map(|c| c as f32)));
        self.positions_version += 1;
    }

    /// `cur_pos` as a shared buffer (n × 3, model units), copied once per change of the
    /// positions: undo steps recorded while the shape stands still share it.
    pub fn cur_pos_shared(&mut self) -> Arc<Vec<[f64; 3]>> {
        let version = self.positions_version;
        match &self.pose_cache {
            Some((v, shared)) if *v == version => Arc::clone(shared),
            _ => {
                let shared = Arc::new(self.cur_pos.clone());
                self.pose_cache = Some((version, Arc::clone(&shared)));
                shared
            }
        }
    }

    /// Sets the current shape to a stored one (an undo step), bit for bit, and keeps
    /// sharing its buffer. Ignored on a length mismatch.
    pub fn restore_cur_pos(&mut self, cur_pos: &Arc<Vec<[f64; 3]>>) {
        if cur_pos.len() != self.vertex_count() {
            return;
        }
        self.cur_pos.clone_from(cur_pos);
        self.positions_changed();
        self.pose_cache = Some((self.positions_version, Arc::clone(cur_pos)));
    }

    /// Replaces the vertex colours (n × RGBA8); ignored on a length mismatch.
    pub fn set_colors(&mut self, colors: Vec<[u8; 4]>) {
        if colors.len() == self.vertex_count() {
            self.colors = Arc::new(colors);
            self.colors_version += 1;
        }
    }

    /// Axis-aligned bounds `(min, max)` of the current shape, or `None` if empty.
    pub fn cur_bounds(&self) -> Option<(glam::Vec3, glam::Vec3)> {
        bounds_f32(&self.cur_pos_f32)
    }

    /// Brings the BVH up to date with the current shape: refit (O(n)) when only
    /// positions changed, built on first use. `None` if it cannot be built.
    pub fn bvh(&mut self) -> Option<&cactus_pick::Bvh> {
        let version = self.positions_version;
        if self.bvh.as_ref().is_none_or(|(v, _)| *v != version) {
            let refitted = self
                .bvh
                .take()
                .and_then(|(_, mut bvh)| bvh.refit(&self.cur_pos_f32).ok().map(|()| bvh));
            let bvh = match refitted {
                Some(bvh) => bvh,
                None => cactus_pick::Bvh::build(&self.cur_pos_f32, &self.triangles).ok()?,
            };
            self.bvh = Some((version, bvh));
        }
        self.bvh.as_ref().map(|(_, bvh)| bvh)
    }

    /// The first hit of a world-space ray with the current (deformed) surface.
    pub fn raycast(&mut self, ray: &cactus_render::Ray) -> Option<cactus_pick::Hit> {
        let pick_ray = cactus_pick::Ray::new(ray.origin.to_array(), ray.dir.to_array());
        self.bvh()?;
        let (_, bvh) = self.bvh.as_ref()?;
        bvh.raycast(&self.cur_pos_f32, &pick_ray).ok().flatten()
    }
}

fn to_f32(pos: &[[f64; 3]]) -> Vec<[f32; 3]> {
    pos.iter().map(|p| p.map(|c| c as f32)).collect()
}

/// Bounds `(min, max)` of f32 points, skipping non-finite ones.
pub fn bounds_f32(points: &[[f32; 3]]) -> Option<(glam::Vec3, glam::Vec3)> {
    let mut lo = glam::Vec3::splat(f32::INFINITY);
    let mut hi = glam::Vec3::splat(f32::NEG_INFINITY);
    for p in points {
        let v = glam::Vec3::from_array(*p);
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    (lo.x <= hi.x).then_some((lo, hi))
}
