//! A demo's suggested first move (side panel ▸ "Try the suggested move",
//! `window.cactus.trySuggestedMove()`), and the count of triangles the current shape has
//! turned over (shown in the status once the solver has settled).

use cactus_arap::RigidTransform;
use cactus_mesh::demo::SuggestedMove;

use crate::editor::{Editor, Level};

impl Editor {
    /// The loaded demo's suggested move, if a demo is loaded.
    pub fn suggested_move(&self) -> Option<SuggestedMove> {
        self.suggested
    }

    /// Applies the demo's suggested move to the first handle (one undo step). Returns the
    /// move, or `None` when no demo is loaded, it has no handle, or the move is bad.
    pub fn try_suggested_move(&mut self) -> Option<SuggestedMove> {
        let m = self.suggested?;
        if self.session.constraints().handles.is_empty() {
            self.messages.push((
                Level::Error,
                "the suggested move needs the demo's handle: reload the demo".into(),
            ));
            return None;
        }
        let rotation = RigidTransform::rotation_from_axis_degrees(m.axis, m.degrees)?;
        self.record_undo();
        let t = self.session.transform_mut(0)?;
        t.rotation = rotation;
        t.translation = m.translation;
        self.session.active_handle = Some(0);
        Some(m)
    }

    /// Triangles the current shape has turned over against the rest shape
    /// ([`cactus_mesh::flipped_triangles`]), counted once per settled shape; `None`
    /// while the solver runs or before a mesh.
    pub fn flipped_triangles(&self) -> Option<usize> {
        let doc = self.doc.as_ref()?;
        let (version, count) = self.flips?;
        (version == doc.positions_version()).then_some(count)
    }

    /// Counts the flipped triangles of a shape the solver has settled on (once per shape).
    pub(crate) fn update_flips(&mut self) {
        let Some(doc) = self.doc.as_ref() else {
            return;
        };
        let s = &self.session.status;
        let settled = s.done() && !s.preparing && !self.session.constraints().is_empty();
        let version = doc.positions_version();
        if !settled || self.flips.is_some_and(|(v, _)| v == version) {
            return;
        }
        let count =
            cactus_mesh::flipped_triangles(&doc.rest_pos, &doc.cur_pos, &doc.triangles).len();
        self.flips = Some((version, count));
    }
}
