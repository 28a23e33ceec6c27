//! The numeric transform of the active handle (as Blender's N panel): its translation in
//! model units and its rotation as XYZ Euler angles in degrees, shown live and editable.
//! One drag of a field, or one typed value, is one undo step.

use cactus_arap::RigidTransform;
use glam::{DMat3, EulerRot};

use crate::editor::Editor;

/// A "nice" step near `x` (> 0): 1, 2 or 5 times a power of ten (for the snapping step of
/// a new mesh, in model units).
pub fn nice_step(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let decade = 10f64.powf(x.log10().floor());
    let m = x / decade;
    let nice = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * decade
}

/// XYZ Euler angles (degrees) of a rotation matrix (row major: `rotation[r][c]`):
/// `R = Rx(x)·Ry(y)·Rz(z)` applied to column vectors, as Blender's "XYZ" mode shows.
pub fn euler_xyz_degrees(rotation: &[[f64; 3]; 3]) -> [f64; 3] {
    let m = DMat3::from_cols_array_2d(rotation).transpose();
    let (x, y, z) = glam::DQuat::from_mat3(&m).to_euler(EulerRot::XYZ);
    // `+ 0.0` turns -0 into 0, which the fields would show as "-0.0°".
    [x, y, z].map(|a| a.to_degrees() + 0.0)
}

/// The rotation matrix (row major) of XYZ Euler angles in degrees; inverse of
/// [`euler_xyz_degrees`].
pub fn rotation_from_euler_xyz_degrees(angles: [f64; 3]) -> [[f64; 3]; 3] {
    let [x, y, z] = angles.map(f64::to_radians);
    let m = DMat3::from_quat(glam::DQuat::from_euler(EulerRot::XYZ, x, y, z));
    m.transpose().to_cols_array_2d()
}

impl Editor {
    /// The "Active handle" fields; nothing without an active handle.
    pub(crate) fn transform_section(&mut self, ui: &mut egui::Ui) {
        let Some(h) = self
            .session
            .active_handle
            .filter(|&h| h < self.session.constraints().handles.len())
        else {
            self.pointer.numeric_edit_open = false;
            return;
        };
        let before = self.session.constraints().handles[h].transform;
        let mut translation = before.translation;
        let mut angles = euler_xyz_degrees(&before.rotation);
        let shown_angles = angles;
        let step = self.gizmo.snapping.distance;
        let mut changed = false;
        let mut editing = false;
        ui.strong(format!("Handle #{} transform", h + 1));
        egui::Grid::new("handle_transform")
            .num_columns(7)
            .spacing([6.0, 4.0])
            .show(ui, |ui| {
                ui.label("Move");
                for (k, axis) in ["X", "Y", "Z"].iter().enumerate() {
                    let label = ui.label(*axis);
                    let r = ui
                        .add(
                            egui::DragValue::new(&mut translation[k])
                                .speed(step * 0.2)
                                .max_decimals(6),
                        )
                        .labelled_by(label.id)
                        .on_hover_text(format!("Translation along {axis}, model units"));
                    changed |= r.changed();
                    editing |= r.dragged() || r.has_focus();
                }
                ui.end_row();
                ui.label("Rotate");
                for (k, axis) in ["X", "Y", "Z"].iter().enumerate() {
                    let label = ui.label(*axis);
                    let r = ui
                        .add(
                            egui::DragValue::new(&mut angles[k])
                                .speed(0.5)
                                .max_decimals(3)
                                .suffix("°"),
                        )
                        .labelled_by(label.id)
                        .on_hover_text(format!(
                            "Euler angle about {axis} (XYZ order), degrees, about the pivot"
                        ));
                    changed |= r.changed();
                    editing |= r.dragged() || r.has_focus();
                }
                ui.end_row();
            });
        if changed {
            let mut t = RigidTransform {
                translation,
                ..before
            };
            // Only a changed angle recomposes the rotation (the Euler round trip is not
            // exact to the bit).
            if angles != shown_angles {
                t.rotation = rotation_from_euler_xyz_degrees(angles);
            }
            let finite = t
                .translation
                .iter()
                .chain(t.rotation.iter().flatten())
                .all(|c| c.is_finite());
            if finite && t != before {
                // One step per interaction: recorded at its first change.
                if !self.pointer.numeric_edit_open {
                    self.record_undo();
                    self.pointer.numeric_edit_open = true;
                }
                if let Some(current) = self.session.transform_mut(h) {
                    *current = t;
                }
            }
        }
        if !editing {
            self.pointer.numeric_edit_open = false;
        }
        if ui
            .small_button("Reset handle")
            .on_hover_text("Back to the identity: no move, no rotation")
            .clicked()
            && before != RigidTransform::IDENTITY
        {
            self.record_undo();
            if let Some(t) = self.session.transform_mut(h) {
                t.rotation = RigidTransform::IDENTITY.rotation;
                t.translation = [0.0; 3];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_are_one_two_or_five_times_a_power_of_ten() {
        assert_eq!(nice_step(0.0213), 0.02);
        assert_eq!(nice_step(0.04), 0.05);
        assert_eq!(nice_step(1.2), 1.0);
        assert_eq!(nice_step(8.0), 10.0);
        assert_eq!(nice_step(f64::NAN), 1.0);
    }

    #[test]
    fn euler_angles_round_trip_and_match_the_axis_rotations() {
        for angles in [[10.0, -20.0, 30.0], [0.0, 0.0, 90.0], [-170.0, 45.0, 5.0]] {
            let r = rotation_from_euler_xyz_degrees(angles);
            let back = euler_xyz_degrees(&r);
            for k in 0..3 {
                assert!((back[k] - angles[k]).abs() < 1e-9, "{angles:?} → {back:?}");
            }
        }
        // A rotation about z alone, from the solver's own constructor.
        let rz = RigidTransform::rotation_from_axis_degrees([0.0, 0.0, 1.0], 30.0).expect("z");
        let e = euler_xyz_degrees(&rz);
        assert!(e[0].abs() < 1e-9 && e[1].abs() < 1e-9 && (e[2] - 30.0).abs() < 1e-9);
        // And about x: the matrix convention (row major, column vectors) agrees.
        let rx = RigidTransform::rotation_from_axis_degrees([1.0, 0.0, 0.0], -25.0).expect("x");
        let back = rotation_from_euler_xyz_degrees(euler_xyz_degrees(&rx));
        for (a, b) in back.iter().flatten().zip(rx.iter().flatten()) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}
