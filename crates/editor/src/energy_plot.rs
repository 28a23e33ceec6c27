//! The energy panel: the solver's status in words and colour, its current numbers, and a
//! plot (egui_plot) of the current edit's iterations on a log scale, with the last few
//! edits faded behind it and a drag drawn as one shaded span. The plotted quantity is the
//! energy, the RMS edge-length error or the relative gradient norm.

use egui::Color32;
use egui_plot::{GridInput, GridMark, Legend, Line, Plot, Span};

use crate::energy_history::Episode;
use crate::session::{Session, SolveStatus};

/// What the plot shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PlotQuantity {
    /// Energy per iteration.
    #[default]
    Energy,
    /// Relative RMS edge-length error, per reported slice of iterations.
    EdgeError,
    /// Gradient norm relative to the edit's start, per reported slice.
    Gradient,
}

impl PlotQuantity {
    fn label(self) -> &'static str {
        match self {
            Self::Energy => "energy",
            Self::EdgeError => "RMS edge error",
            Self::Gradient => "relative gradient",
        }
    }
}

/// The plot's settings (kept by the editor across frames).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlotSettings {
    /// The plotted quantity.
    pub quantity: PlotQuantity,
    /// How many earlier edits are drawn, faded, behind the current one.
    pub earlier: usize,
}

impl Default for PlotSettings {
    fn default() -> Self {
        Self {
            quantity: PlotQuantity::Energy,
            earlier: 2,
        }
    }
}

const CURRENT: Color32 = Color32::from_rgb(120, 200, 140);
const DRAG: Color32 = Color32::from_rgb(110, 150, 230);

/// The status in words and its colour: `converged` in green, `stopped` at the iteration
/// cap in orange (not settled), `solving` in blue, `failed` in red.
pub fn status_text(status: &SolveStatus) -> (String, Color32) {
    match status.word() {
        "preparing" => (
            "Preparing the system…".into(),
            Color32::from_rgb(230, 190, 60),
        ),
        "converged" => ("Converged".into(), Color32::from_rgb(110, 200, 110)),
        "stopped" => (
            format!(
                "Stopped at the cap of {} iterations: not converged (gradient {:.1e})",
                status.iterations, status.relative_gradient
            ),
            Color32::from_rgb(230, 140, 60),
        ),
        "restored" => (
            "Restored (an undo step from before the shape settled)".into(),
            Color32::from_rgb(190, 170, 230),
        ),
        "failed" => ("Failed".into(), Color32::from_rgb(230, 90, 90)),
        "idle" => ("Idle".into(), Color32::from_rgb(150, 150, 150)),
        _ => (
            format!("Solving… gradient {:.1e}", status.relative_gradient),
            Color32::from_rgb(120, 170, 240),
        ),
    }
}

/// Draws the status line, the plot controls and the plot.
pub fn energy_panel(
    ui: &mut egui::Ui,
    session: &Session,
    settings: &mut PlotSettings,
    flipped: Option<usize>,
) {
    let status = &session.status;
    ui.horizontal_wrapped(|ui| {
        let (text, color) = status_text(status);
        ui.colored_label(color, egui::RichText::new(text).strong())
            .on_hover_text(format!("the solver runs on: {}", session.engine_name()));
        if let Some(n) = flipped.filter(|&n| n > 0) {
            ui.separator();
            ui.colored_label(
                Color32::from_rgb(230, 140, 60),
                format!("{n} triangle{} flipped", if n == 1 { "" } else { "s" }),
            )
            .on_hover_text(
                "Triangles the edit turned over (a fold): try a smaller move, more \
                 anchors, or the smooth-rotations energy",
            );
        }
        ui.separator();
        // The edit's count, as the plot shows it; a drag starts the solver afresh at
        // every move of the handle, which the hover text gives.
        let edit_iterations = session.history.current().map_or(0, |e| e.iterations());
        ui.label(format!("iterations: {edit_iterations}"))
            .on_hover_text(format!(
                "iterations of this edit (the plot); {} since the handle last moved",
                status.iterations
            ));
        ui.separator();
        ui.label(format!("{:.2} ms/iteration", status.last_iteration_ms));
        ui.separator();
        ui.label(format!(
            "RMS edge error: {:.3}%",
            status.rms_edge_error * 100.0
        ));
        ui.separator();
        ui.label(format!("factorization: {:.0} ms", status.factor_ms));
        if let Some(e) = session.history.last_energy() {
            ui.separator();
            ui.label(format!("E = {e:.4e}"));
        }
    });
    ui.horizontal(|ui| {
        ui.label("Plot:");
        for q in [
            PlotQuantity::Energy,
            PlotQuantity::EdgeError,
            PlotQuantity::Gradient,
        ] {
            ui.selectable_value(&mut settings.quantity, q, q.label());
        }
        ui.separator();
        ui.label("earlier edits:");
        ui.add(egui::DragValue::new(&mut settings.earlier).range(0..=7));
    });
    plot(ui, session, *settings);
}

/// One episode's points `[iteration, log10(value)]` for `quantity`, values clamped to
/// `floor` (rounding noise of a rigid pose).
fn series(ep: &Episode, quantity: PlotQuantity, floor: f64) -> Vec<[f64; 2]> {
    let log = |v: f64| v.max(floor).log10();
    match quantity {
        PlotQuantity::Energy => ep
            .energy
            .iter()
            .enumerate()
            .filter(|(_, e)| e.is_finite())
            .map(|(i, &e)| [(ep.dropped + i) as f64, log(e)])
            .collect(),
        PlotQuantity::EdgeError | PlotQuantity::Gradient => {
            let samples = if quantity == PlotQuantity::EdgeError {
                &ep.rms_edge_error
            } else {
                &ep.gradient
            };
            samples
                .iter()
                .filter(|p| p[1].is_finite())
                .map(|p| [p[0], log(p[1])])
                .collect()
        }
    }
}

/// Grid marks on a log10 axis: every decade, and 2 and 5 within decades when the range
/// spans less than two of them.
pub fn log_marks(lo: f64, hi: f64) -> Vec<GridMark> {
    let mut marks = Vec::new();
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return marks;
    }
    let fine = hi - lo < 2.0;
    let (first, last) = (lo.floor() as i64 - 1, hi.ceil() as i64 + 1);
    // Far too many decades (noise down to 1e-300): label every k-th.
    let step = ((last - first) / 12).max(1);
    for d in first..=last {
        if d.rem_euclid(step) == 0 {
            marks.push(GridMark {
                value: d as f64,
                step_size: step as f64,
            });
        }
        if fine {
            for m in [2f64, 5.0] {
                marks.push(GridMark {
                    value: d as f64 + m.log10(),
                    step_size: 0.3,
                });
            }
        }
    }
    marks.retain(|m| m.value >= lo - 1e-9 && m.value <= hi + 1e-9);
    marks
}

/// Grid marks at whole iterations: steps of 1, 2 or 5 times a power of ten, about six
/// across the range (egui_plot labels marks at least 60 points apart).
pub fn iteration_marks(lo: f64, hi: f64) -> Vec<GridMark> {
    let span = (hi - lo).max(1.0);
    let step = crate::transform_panel::nice_step(span / 6.0).max(1.0);
    let mut marks = Vec::new();
    let mut x = (lo / step).ceil() * step;
    while x <= hi {
        marks.push(GridMark {
            value: x,
            step_size: step,
        });
        x += step;
    }
    marks
}

/// The label of a log10 axis value: `1e-3`, `2e-3`, …
pub fn log_label(y: f64) -> String {
    format!("{:.0e}", 10f64.powf(y))
}

fn plot(ui: &mut egui::Ui, session: &Session, settings: PlotSettings) {
    let history = &session.history;
    let quantity = settings.quantity;
    let episodes: Vec<&Episode> = history.episodes().collect();
    let shown = &episodes[episodes.len().saturating_sub(settings.earlier + 1)..];
    let floor = match quantity {
        PlotQuantity::Energy if session.energy_floor() > 0.0 => session.energy_floor(),
        _ => 1e-16,
    };
    let lines: Vec<(&Episode, Vec<[f64; 2]>)> = shown
        .iter()
        .map(|ep| (*ep, series(ep, quantity, floor)))
        .collect();
    // The y range covers the shown values above the floor; floor values sit on the bottom.
    let (mut lo, mut hi) = lines
        .iter()
        .flat_map(|(_, pts)| pts.iter())
        .filter(|p| p[1] > floor.log10())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[1]), hi.max(p[1]))
        });
    if lo > hi {
        (lo, hi) = (floor.log10(), floor.log10() + 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(0.05);
    let (y_min, y_max) = (lo - pad, hi + pad);
    let x_max = lines
        .iter()
        .filter_map(|(_, pts)| pts.last().map(|p| p[0]))
        .fold(10.0, f64::max);
    let x_min = lines
        .last()
        .and_then(|(_, pts)| pts.first().map(|p| p[0]))
        .unwrap_or(0.0)
        .min(0.0);
    let current = lines.last().map(|(ep, _)| ep.number);
    Plot::new("energy_plot")
        .height(ui.available_height().max(80.0))
        .allow_zoom(false)
        .allow_drag(false)
        .allow_scroll(false)
        .legend(Legend::default().position(egui_plot::Corner::RightTop))
        .x_axis_label("iteration of the edit")
        .y_axis_label(quantity.label())
        .x_grid_spacer(|input: GridInput| iteration_marks(input.bounds.0, input.bounds.1))
        .y_grid_spacer(|input: GridInput| log_marks(input.bounds.0, input.bounds.1))
        .x_axis_formatter(|mark, _| format!("{}", mark.value.round() as i64))
        .y_axis_formatter(|mark, _| log_label(mark.value))
        .label_formatter(|hover| match hover {
            egui_plot::HoverPosition::NearDataPoint {
                plot_name,
                position,
                ..
            } => Some(format!(
                "{plot_name}\niteration {}: {:.3e}",
                position.x.round() as i64,
                10f64.powf(position.y)
            )),
            egui_plot::HoverPosition::Elsewhere { .. } => None,
        })
        .show(ui, |plot| {
            plot.set_plot_bounds_y(y_min..=y_max);
            plot.set_plot_bounds_x(x_min..=x_max);
            if let Some((ep, _)) = lines.last()
                && let Some([a, b]) = ep.drag
            {
                plot.span(
                    Span::new("drag", a as f64..=b as f64)
                        .fill(DRAG.gamma_multiply(0.18))
                        .border_color(DRAG.gamma_multiply(0.5)),
                );
            }
            for (ep, pts) in lines {
                let is_current = Some(ep.number) == current;
                let state = if !ep.settled {
                    ""
                } else if ep.capped {
                    ", stopped"
                } else {
                    ", converged"
                };
                let name = if is_current {
                    format!("edit {} (current{state})", ep.number)
                } else {
                    format!("edit {}{state}", ep.number)
                };
                let (width, color) = if is_current {
                    (1.8, CURRENT)
                } else {
                    (1.0, Color32::from_gray(150).gamma_multiply(0.55))
                };
                plot.line(
                    Line::new(name, pts)
                        .stroke(egui::Stroke::new(width, color))
                        .allow_hover(is_current),
                );
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_axes_get_a_label_at_every_decade() {
        let marks = log_marks(-6.2, -1.1);
        let values: Vec<f64> = marks.iter().map(|m| m.value).collect();
        assert_eq!(values, [-6.0, -5.0, -4.0, -3.0, -2.0]);
        assert_eq!(log_label(-3.0), "1e-3");
        // Less than two decades: 2 and 5 in between too.
        let marks = log_marks(-3.1, -2.0);
        let labels: Vec<String> = marks.iter().map(|m| log_label(m.value)).collect();
        assert_eq!(labels, ["1e-3", "2e-3", "5e-3", "1e-2"]);
        // Hundreds of decades of noise: still at most a dozen or so labels.
        assert!(log_marks(-300.0, 0.0).len() <= 14);
    }

    #[test]
    fn iteration_ticks_are_whole_and_round() {
        let marks = iteration_marks(0.0, 10.0);
        assert!(marks.iter().all(|m| m.value.fract() == 0.0));
        assert_eq!(marks.first().map(|m| m.value), Some(0.0));
        assert!(marks.len() >= 4 && marks.len() <= 11);
        let marks = iteration_marks(0.0, 1400.0);
        assert!(marks.iter().all(|m| m.value % 100.0 == 0.0));
    }

    #[test]
    fn statuses_read_as_words_not_checkboxes() {
        let mut s = SolveStatus {
            capped: true,
            iterations: 100,
            ..Default::default()
        };
        let (text, _) = status_text(&s);
        assert!(
            text.contains("not converged") && text.contains("100"),
            "{text}"
        );
        s.capped = false;
        s.converged = true;
        assert_eq!(status_text(&s).0, "Converged");
        assert!(!status_text(&s).0.contains('☐'));
    }
}
