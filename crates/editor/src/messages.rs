//! The Messages panel's log: what the editor tells the user (load reports, repairs, errors,
//! solver problems), oldest first, each tagged with the mesh it concerns, bounded, and
//! the latest error shown once more as a notification over the view that fades.

use std::collections::VecDeque;

use crate::editor::Level;

/// Lines kept; older ones are dropped (and counted).
pub const MAX_LINES: usize = 200;

/// How long an error's notification stays, ms (it fades over the last third).
pub const NOTIFICATION_MS: f64 = 6000.0;

/// What a line belongs to.
#[derive(Clone, Debug)]
struct Meta {
    /// The mesh loaded when the line was added ("" before any).
    mesh: String,
}

/// The log; see the module docs.
#[derive(Clone, Debug, Default)]
pub struct Messages {
    lines: VecDeque<(Level, String)>,
    meta: VecDeque<Meta>,
    mesh: String,
    dropped: usize,
    /// The latest error and when it came (ms, [`crate::session::now_ms`]).
    notification: Option<(String, f64)>,
}

impl Messages {
    /// Adds a line about the current mesh; an error also becomes the notification.
    pub fn push(&mut self, (level, text): (Level, String)) {
        if level == Level::Error {
            self.notification = Some((text.clone(), crate::session::now_ms()));
        }
        self.lines.push_back((level, text));
        self.meta.push_back(Meta {
            mesh: self.mesh.clone(),
        });
        while self.lines.len() > MAX_LINES {
            self.lines.pop_front();
            self.meta.pop_front();
            self.dropped += 1;
        }
    }

    /// Lines added from now on concern mesh `name` (call when a mesh loads).
    pub fn set_mesh(&mut self, name: &str) {
        name.clone_into(&mut self.mesh);
    }

    /// The lines, oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &(Level, String)> + '_ {
        self.lines.iter()
    }

    /// The lines, oldest first, grouped by the mesh they concern: `(mesh, lines)` in the
    /// order the groups began.
    pub fn groups(&self) -> Vec<(&str, Vec<&(Level, String)>)> {
        let mut groups: Vec<(&str, Vec<&(Level, String)>)> = Vec::new();
        for (line, meta) in self.lines.iter().zip(&self.meta) {
            match groups.last_mut() {
                Some((mesh, lines)) if *mesh == meta.mesh => lines.push(line),
                _ => groups.push((&meta.mesh, vec![line])),
            }
        }
        groups
    }

    /// Number of lines.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Lines dropped for [`MAX_LINES`] since the last clear.
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    /// Forgets every line and the notification.
    pub fn clear(&mut self) {
        self.lines.clear();
        self.meta.clear();
        self.dropped = 0;
        self.notification = None;
    }

    /// The error to show over the view at `now_ms` and its opacity (1 → 0 over the last
    /// third of [`NOTIFICATION_MS`]); `None` once it has faded.
    pub fn notification(&self, now_ms: f64) -> Option<(&str, f32)> {
        let (text, at) = self.notification.as_ref()?;
        let age = now_ms - at;
        if !(0.0..NOTIFICATION_MS).contains(&age) {
            return None;
        }
        let fade_from = NOTIFICATION_MS * 2.0 / 3.0;
        let alpha = if age < fade_from {
            1.0
        } else {
            1.0 - (age - fade_from) / (NOTIFICATION_MS - fade_from)
        };
        Some((text, alpha as f32))
    }

    /// Dismisses the notification (a click on it).
    pub fn dismiss_notification(&mut self) {
        self.notification = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_keep_their_order_and_group_by_mesh() {
        let mut m = Messages::default();
        m.set_mesh("a.obj");
        m.push((Level::Info, "a: 10 vertices".into()));
        m.push((Level::Info, "a: repaired".into()));
        m.set_mesh("b.off");
        m.push((Level::Error, "b: bad".into()));
        let groups = m.groups();
        assert_eq!(groups.len(), 2);
        assert_eq!(groups[0].0, "a.obj");
        assert_eq!(groups[0].1[1].1, "a: repaired", "oldest first");
        assert_eq!(groups[1].1[0].0, Level::Error);
        assert_eq!(
            m.iter().next().map(|l| l.1.as_str()),
            Some("a: 10 vertices")
        );
    }

    #[test]
    fn the_log_is_bounded_and_an_error_fades_as_a_notification() {
        let mut m = Messages::default();
        for i in 0..MAX_LINES + 5 {
            m.push((Level::Info, format!("{i}")));
        }
        assert_eq!((m.len(), m.dropped()), (MAX_LINES, 5));
        assert!(
            m.notification(crate::session::now_ms()).is_none(),
            "info: none"
        );
        m.push((Level::Error, "oops".into()));
        let now = crate::session::now_ms();
        assert_eq!(m.notification(now), Some(("oops", 1.0)));
        let (_, alpha) = m.notification(now + NOTIFICATION_MS * 0.9).expect("fading");
        assert!(alpha > 0.0 && alpha < 0.5, "{alpha}");
        assert!(m.notification(now + NOTIFICATION_MS + 1.0).is_none());
        m.dismiss_notification();
        assert!(m.notification(now).is_none());
    }
}
