//! The energy panel: energy per iteration on a log scale (egui_plot), with markers where
//! the constraints changed, and the solver's current numbers.

use crate::session::Session;

/// Draws the energy plot and the status numbers of `session`.
pub fn energy_panel(ui: &mut egui::Ui, session: &Session) {
    let status = &session.status;
    ui.horizontal_wrapped(|ui| {
        let (text, color) = match status.word() {
            "preparing" => (
                "preparing system…".to_string(),
                egui::Color32::from_rgb(230, 190, 60),
            ),
            "converged" => (
                "converged".to_string(),
                egui::Color32::from_rgb(110, 200, 110),
            ),
            "stopped" => (
                format!(
                    "stopped at {} iterations (not converged: gradient {:.1e})",
                    status.iterations, status.relative_gradient
                ),
                egui::Color32::from_rgb(230, 140, 60),
            ),
            "failed" => ("failed".to_string(), egui::Color32::from_rgb(230, 90, 90)),
            "idle" => ("idle".to_string(), egui::Color32::from_rgb(150, 150, 150)),
            _ => (
                format!("solving… gradient {:.1e}", status.relative_gradient),
                egui::Color32::from_rgb(120, 170, 240),
            ),
        };
        ui.colored_label(color, egui::RichText::new(text).strong())
            .on_hover_text(format!("the solver runs on: {}", session.engine_name()));
        ui.separator();
        ui.label(format!("iterations: {}", status.iterations));
        ui.separator();
        ui.label(format!("{:.2} ms/iteration", status.last_iteration_ms));
        ui.separator();
        ui.label(format!(
            "RMS edge error: {:.3}%",
            status.rms_edge_error * 100.0
        ));
        ui.separator();
        ui.label(format!("factorization: {:.0} ms", status.factor_ms));
        if let Some(e) = session.history.energy.last() {
            ui.separator();
            ui.label(format!("E = {e:.4e}"));
        }
    });
    let energy = &session.history.energy;
    // log10 of the energy. Energies at the solver's rounding floor (rigid poses, whose
    // energy is zero up to rounding) are drawn on it, so they do not stretch the axis
    // over tens of decades of noise.
    let floor = if session.energy_floor() > 0.0 {
        session.energy_floor()
    } else {
        energy
            .iter()
            .copied()
            .filter(|e| *e > 0.0 && e.is_finite())
            .fold(f64::INFINITY, f64::min)
            .min(1.0)
            * 1e-3
    };
    // The y range covers the energies above the floor, so the fall within each episode
    // is visible; floor values sit on the bottom edge.
    let (mut lo, mut hi) = energy
        .iter()
        .filter(|e| e.is_finite() && **e > floor)
        .map(|e| e.log10())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
            (lo.min(y), hi.max(y))
        });
    if lo > hi {
        (lo, hi) = (floor.log10(), floor.log10() + 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(0.05);
    let (y_min, y_max) = (lo - pad, hi + pad);
    let points: Vec<[f64; 2]> = energy
        .iter()
        .enumerate()
        .filter(|(_, e)| e.is_finite())
        .map(|(i, e)| [i as f64, e.max(floor).log10().max(y_min)])
        .collect();
    egui_plot::Plot::new("energy_plot")
        .height(ui.available_height().max(80.0))
        .allow_zoom(false)
        .allow_drag(false)
        .allow_scroll(false)
        .x_axis_label("iteration")
        .y_axis_label("energy")
        .y_axis_formatter(|mark, _| format!("{:.1e}", 10f64.powf(mark.value)))
        .show(ui, |plot| {
            plot.set_plot_bounds_y(y_min..=y_max);
            plot.set_plot_bounds_x(0.0..=(energy.len().saturating_sub(1)).max(1) as f64);
            plot.line(
                egui_plot::Line::new("energy", points).stroke(egui::Stroke::new(
                    1.5,
                    egui::Color32::from_rgb(120, 200, 140),
                )),
            );
            for &m in &session.history.marks {
                plot.vline(
                    egui_plot::VLine::new("constraints changed", m as f64).stroke(
                        egui::Stroke::new(1.0, egui::Color32::from_rgb(200, 120, 60)),
                    ),
                );
            }
        });
}
