//! Panels around the 3D view: menu bar, tools and solver settings, mesh info and
//! messages, the energy panel and the status bar.

use cactus_arap::{EnergyKind, Init, Method, StopKind, WeightKind};

use crate::editor::{Editor, Level};
use crate::files::FileKind;
use crate::gizmo::GizmoKind;
use crate::selection::{self, Tool};

impl Editor {
    pub(crate) fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::Panel::top("menu_bar").show(ui, |ui| {
            egui::MenuBar::new().ui(ui, |ui| {
                ui.menu_button("File", |ui| {
                    if ui.button("Open mesh…").clicked() {
                        self.request_open(FileKind::Mesh);
                        ui.close();
                    }
                    ui.menu_button("Open demo", |ui| {
                        for name in cactus_mesh::demo::names() {
                            if ui.button(*name).clicked() {
                                let r = self.load_demo(name);
                                self.report(r);
                                ui.close();
                            }
                        }
                    });
                    ui.separator();
                    ui.menu_button("Export deformed mesh", |ui| {
                        for (label, format) in [
                            ("OBJ", cactus_mesh::Format::Obj),
                            ("OFF", cactus_mesh::Format::Off),
                            ("PLY", cactus_mesh::Format::Ply),
                        ] {
                            if ui.button(label).clicked() {
                                let r = self.export_mesh(format);
                                self.report(r);
                                ui.close();
                            }
                        }
                    });
                    ui.separator();
                    if ui.button("Save scene (SCENE.json)…").clicked() {
                        let r = self.save_scene();
                        self.report(r);
                        ui.close();
                    }
                    if ui.button("Load scene…").clicked() {
                        self.request_open(FileKind::Scene);
                        ui.close();
                    }
                    #[cfg(not(target_arch = "wasm32"))]
                    {
                        ui.separator();
                        if ui
                            .button("Open by path…")
                            .on_hover_text("type a file path (for desktops without a file dialog)")
                            .clicked()
                        {
                            self.open_path_dialog(None, FileKind::Mesh);
                            ui.close();
                        }
                    }
                });
                ui.menu_button("Edit", |ui| {
                    if ui
                        .add_enabled(self.undo.undo_len() > 0, egui::Button::new("Undo (Ctrl+Z)"))
                        .clicked()
                    {
                        self.undo();
                    }
                    if ui
                        .add_enabled(
                            self.undo.redo_len() > 0,
                            egui::Button::new("Redo (Ctrl+Shift+Z)"),
                        )
                        .clicked()
                    {
                        self.redo();
                    }
                });
                ui.menu_button("View", |ui| {
                    ui.checkbox(&mut self.view.settings.wireframe, "Wireframe");
                    ui.checkbox(&mut self.view.settings.grid, "Ground grid");
                    if ui.button("Frame mesh (F)").clicked() {
                        self.frame_all();
                        ui.close();
                    }
                    if ui
                        .add_enabled(
                            self.active_gizmo_centre().is_some(),
                            egui::Button::new("Frame handle (.)"),
                        )
                        .clicked()
                    {
                        self.frame_handle();
                        ui.close();
                    }
                    if ui.button("Reset view (Shift+F)").clicked() {
                        self.reset_view();
                        ui.close();
                    }
                    ui.separator();
                    use cactus_render::camera::StandardView as V;
                    for (view, key) in [
                        (V::Front, "Shift+1"),
                        (V::Back, "Ctrl+Shift+1"),
                        (V::Left, "Ctrl+Shift+3"),
                        (V::Right, "Shift+3"),
                        (V::Top, "Shift+7"),
                        (V::Bottom, "Ctrl+Shift+7"),
                    ] {
                        if ui.button(format!("{} ({key})", view.label())).clicked() {
                            self.standard_view(view);
                            ui.close();
                        }
                    }
                    ui.separator();
                    use cactus_render::{Projection, UpAxis};
                    ui.horizontal(|ui| {
                        ui.label("Axis:");
                        for (axis, name) in [(UpAxis::Y, "Y up"), (UpAxis::Z, "Z up")] {
                            if ui
                                .selectable_label(self.view.camera.up == axis, name)
                                .on_hover_text("The axis that points up (Z for most scans and CAD)")
                                .clicked()
                            {
                                self.set_up_axis(axis);
                            }
                        }
                    });
                    let ortho = self.view.camera.projection == Projection::Orthographic;
                    if ui
                        .selectable_label(ortho, "Orthographic (5)")
                        .on_hover_text("Parallel projection; 5 switches back and forth")
                        .clicked()
                    {
                        self.toggle_projection();
                    }
                });
            });
        });
    }

    pub(crate) fn status_bar(&mut self, ui: &mut egui::Ui) {
        egui::Panel::bottom("status_bar").show(ui, |ui| {
            ui.horizontal(|ui| {
                let b = self.backend();
                if b.adapter.is_empty() {
                    ui.label(format!("Graphics: {}", b.name));
                } else {
                    ui.label(format!("Graphics: {} ({})", b.name, b.adapter));
                }
                ui.separator();
                match &self.doc {
                    Some(doc) => ui.label(format!(
                        "{}: {} vertices, {} triangles",
                        doc.name,
                        doc.vertex_count(),
                        doc.triangle_count()
                    )),
                    None => ui.label("no mesh"),
                };
                ui.separator();
                ui.label(format!(
                    "{} static · {} handle(s)",
                    self.session.constraints().static_vertices.len(),
                    self.session.constraints().handles.len()
                ));
            });
        });
    }

    pub(crate) fn energy_panel(&mut self, ui: &mut egui::Ui) {
        egui::Panel::bottom("energy_panel")
            .resizable(true)
            .default_size(170.0)
            .show(ui, |ui| {
                let flipped = self.flipped_triangles();
                crate::energy_plot::energy_panel(
                    ui,
                    &self.session,
                    &mut self.plot_settings,
                    flipped,
                );
            });
    }

    pub(crate) fn side_panel(&mut self, ui: &mut egui::Ui) {
        // At most half the window: a wide field (a handle's translation of 1e150 has 151
        // digits) would otherwise widen the panel over the whole view.
        let max_width = (ui.available_width() * 0.5).max(270.0);
        egui::Panel::left("side_panel")
            .resizable(true)
            .default_size(270.0)
            .max_size(max_width)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    ui.heading("Cactus");
                    ui.label("As-rigid-as-possible mesh editing");
                    ui.separator();
                    self.tools_section(ui);
                    ui.separator();
                    self.solver_section(ui);
                    ui.separator();
                    self.info_section(ui);
                });
            });
    }

    fn tools_section(&mut self, ui: &mut egui::Ui) {
        ui.strong("Tools");
        ui.horizontal_wrapped(|ui| {
            for tool in [Tool::Navigate, Tool::Static, Tool::Handle, Tool::Erase] {
                ui.selectable_value(&mut self.tool, tool, tool.label());
            }
        });
        ui.horizontal(|ui| {
            ui.label("Brush");
            ui.add(
                egui::Slider::new(&mut self.brush_radius_frac, crate::BRUSH_RADIUS_RANGE)
                    .logarithmic(true)
                    .custom_formatter(|v, _| format!("{:.1}%", v * 100.0)),
            )
            .on_hover_text("Radius as a share of the mesh size ([ and ], or Ctrl+wheel)");
        });
        ui.horizontal_wrapped(|ui| {
            if ui
                .selectable_label(self.pointer.box_armed, "Box select")
                .on_hover_text("Next drag selects visible vertices in a box (or Alt+drag)")
                .clicked()
            {
                self.pointer.box_armed = !self.pointer.box_armed;
            }
            if ui.button("Clear").clicked() {
                self.record_undo();
                let (constraints, active) = self.session.constraints_mut();
                selection::clear(constraints, active, self.tool);
                self.drop_undo_if_unchanged();
            }
            if ui.button("Invert").clicked()
                && let Some(doc) = &self.doc
            {
                let mut mask = vec![false; doc.vertex_count()];
                for t in doc.triangles.iter() {
                    for &v in t {
                        if let Some(m) = mask.get_mut(v as usize) {
                            *m = true;
                        }
                    }
                }
                self.record_undo();
                let (constraints, active) = self.session.constraints_mut();
                selection::invert(constraints, active, self.tool, &mask);
                self.drop_undo_if_unchanged();
            }
        });
        ui.label("Click: select a vertex · drag: paint · Shift adds · Ctrl removes");
        ui.add_space(4.0);
        ui.strong("Gizmo");
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.gizmo.kind, GizmoKind::Translate, "Move (W/G)");
            ui.selectable_value(&mut self.gizmo.kind, GizmoKind::Rotate, "Rotate (E/R)");
        });
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.gizmo.local, "Local axes");
            ui.checkbox(&mut self.gizmo.snapping.enabled, "Snap");
        });
        if self.gizmo.snapping.enabled {
            ui.horizontal(|ui| {
                ui.label("Steps:");
                let speed = self.gizmo.snapping.distance * 0.05;
                ui.add(
                    egui::DragValue::new(&mut self.gizmo.snapping.distance)
                        .range(1e-9..=1e9)
                        .speed(speed)
                        .max_decimals(6)
                        .suffix(" units"),
                )
                .on_hover_text("Move step, model units");
                ui.add(
                    egui::DragValue::new(&mut self.gizmo.snapping.angle_deg)
                        .range(1.0..=90.0)
                        .suffix("°"),
                )
                .on_hover_text("Rotation step, degrees");
            });
        }
        let handles = self.session.constraints().handles.len();
        if handles > 0 {
            ui.horizontal_wrapped(|ui| {
                ui.label("Active handle:");
                for h in 0..handles {
                    let active = self.session.active_handle == Some(h);
                    if ui.selectable_label(active, format!("#{}", h + 1)).clicked() {
                        self.session.active_handle = Some(h);
                    }
                }
            });
        }
        ui.label("Arrows / PageUp / PageDown move the active handle");
        if let Some(m) = self.suggested
            && ui
                .button("Try the suggested move")
                .on_hover_text(m.description)
                .clicked()
        {
            self.try_suggested_move();
        }
        ui.add_space(4.0);
        self.transform_section(ui);
    }

    fn solver_section(&mut self, ui: &mut egui::Ui) {
        ui.strong("Solver");
        let mut options = self.session.options;
        let mut run = self.session.run;
        egui::Grid::new("solver_grid")
            .num_columns(2)
            .show(ui, |ui| {
                ui.label("Energy");
                egui::ComboBox::from_id_salt("energy")
                    .selected_text(match options.energy {
                        EnergyKind::Spokes => "spokes",
                        EnergyKind::SpokesAndRims => "spokes-and-rims",
                        EnergyKind::SmoothRotations => "smooth-rotations",
                    })
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut options.energy, EnergyKind::Spokes, "spokes")
                            .on_hover_text("Sorkine & Alexa: the one-ring of every vertex");
                        ui.selectable_value(
                            &mut options.energy,
                            EnergyKind::SpokesAndRims,
                            "spokes-and-rims",
                        )
                        .on_hover_text("Chao et al.: every edge of the incident triangles");
                        ui.selectable_value(
                            &mut options.energy,
                            EnergyKind::SmoothRotations,
                            "smooth-rotations",
                        )
                        .on_hover_text(
                            "Spokes plus a bending term between neighbouring rotations \
                             (CGAL's SRE-ARAP): no creases near small handles",
                        );
                    });
                ui.end_row();
                if options.energy == EnergyKind::SmoothRotations {
                    ui.label("Smoothness");
                    ui.add(
                        egui::Slider::new(&mut options.smoothness, 0.0..=1.0)
                            .logarithmic(true)
                            .smallest_positive(1e-4)
                            .max_decimals(4),
                    )
                    .on_hover_text(
                        "α of the bending term (CGAL's default 0.02); no new factorization",
                    );
                    ui.end_row();
                }
                ui.label("Weights");
                egui::ComboBox::from_id_salt("weights")
                    .selected_text(match options.weights {
                        WeightKind::Cotan => "cotan",
                        WeightKind::CotanClamped => "cotan-clamped",
                        WeightKind::CotanAngleClamped => "cotan-angle-clamped",
                        WeightKind::Uniform => "uniform",
                    })
                    .show_ui(ui, |ui| {
                        ui.selectable_value(
                            &mut options.weights,
                            WeightKind::CotanClamped,
                            "cotan-clamped",
                        );
                        ui.selectable_value(
                            &mut options.weights,
                            WeightKind::CotanAngleClamped,
                            "cotan-angle-clamped",
                        )
                        .on_hover_text("CGAL's: each cotangent clamped at 0");
                        ui.selectable_value(&mut options.weights, WeightKind::Cotan, "cotan");
                        ui.selectable_value(&mut options.weights, WeightKind::Uniform, "uniform");
                    });
                ui.end_row();
                ui.label("Initialisation");
                egui::ComboBox::from_id_salt("init")
                    .selected_text(match run.init {
                        Init::Rest => "rest",
                        Init::Laplacian => "laplacian",
                    })
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut run.init, Init::Rest, "rest");
                        ui.selectable_value(&mut run.init, Init::Laplacian, "laplacian");
                    });
                ui.end_row();
                // The per-frame budget only matters on the UI thread; a worker iterates
                // on its own.
                if self.session.runs_inline() {
                    ui.label("Time budget");
                    ui.add(
                        egui::DragValue::new(&mut self.session.budget_ms)
                            .range(1.0..=100.0)
                            .suffix(" ms/frame"),
                    );
                    ui.end_row();
                }
                ui.label("Method");
                egui::ComboBox::from_id_salt("method")
                    .selected_text(method_name(options.method))
                    .show_ui(ui, |ui| {
                        for m in [Method::Anderson, Method::Multilevel, Method::LocalGlobal] {
                            ui.selectable_value(&mut options.method, m, method_name(m));
                        }
                    })
                    .response
                    .on_hover_text(
                        "anderson: accelerated iterations (default); multilevel: a coarse \
                         solve first, for large bends of big meshes; local-global: the \
                         paper's plain iteration",
                    );
                ui.end_row();
                ui.label("Stop when");
                egui::ComboBox::from_id_salt("stop")
                    .selected_text(match run.stop {
                        StopKind::Gradient => "gradient ≤ tolerance",
                        StopKind::EnergyChange => "energy change ≤ tolerance",
                    })
                    .show_ui(ui, |ui| {
                        let before = run.stop;
                        ui.selectable_value(
                            &mut run.stop,
                            StopKind::Gradient,
                            "gradient ≤ tolerance",
                        );
                        ui.selectable_value(
                            &mut run.stop,
                            StopKind::EnergyChange,
                            "energy change ≤ tolerance",
                        );
                        if run.stop != before {
                            run.tolerance = run.stop.default_tolerance();
                        }
                    });
                ui.end_row();
                ui.label("Tolerance");
                let mut exponent = run.tolerance.log10();
                if ui
                    .add(
                        egui::DragValue::new(&mut exponent)
                            .range(-12.0..=-1.0)
                            .speed(0.05)
                            .custom_formatter(|e, _| format!("{:.1e}", 10f64.powf(e))),
                    )
                    .changed()
                {
                    run.tolerance = 10f64.powf(exponent);
                }
                ui.end_row();
                ui.label("Safety limit");
                ui.add(egui::DragValue::new(&mut run.max_iterations).range(1..=100_000));
                ui.end_row();
            });
        self.session.options = options;
        self.session.run = run;
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Re-initialise")
                .on_hover_text("Restart from the chosen initialisation")
                .clicked()
                && self.doc.is_some()
            {
                self.session.initialise();
            }
            if ui
                .button("Reset pose")
                .on_hover_text("Put the handles back and return to rest")
                .clicked()
                && self.doc.is_some()
            {
                self.record_undo();
                if let Some(doc) = self.doc.as_mut() {
                    self.session.reset_pose(doc);
                }
            }
            if ui
                .button("Apply as rest")
                .on_hover_text("Make the current shape the new rest shape")
                .clicked()
                && self.doc.is_some()
            {
                // It clears the undo history: ask first when there is any.
                if self.undo.undo_len() + self.undo.redo_len() > 0 {
                    self.confirm_apply_rest = true;
                } else {
                    self.apply_as_rest();
                }
            }
        });
        ui.checkbox(&mut self.view.settings.wireframe, "Wireframe");
        if let Some(msg) = &self.session.status.message {
            ui.label(msg);
        }
    }

    /// The latest error as a notification at the top of the view, fading out (a click
    /// dismisses it; the line stays in Messages).
    pub(crate) fn error_notification(&mut self, ui: &egui::Ui) {
        let now = crate::session::now_ms();
        let Some((text, alpha)) = self.messages.notification(now) else {
            return;
        };
        let text = text.to_owned();
        let rect = self.view.rect;
        let response = egui::Area::new(egui::Id::new("error_notification"))
            .fixed_pos(egui::pos2(rect.center().x, rect.top() + 12.0))
            .pivot(egui::Align2::CENTER_TOP)
            .order(egui::Order::Foreground)
            .show(ui.ctx(), |ui| {
                ui.set_opacity(alpha);
                egui::Frame::popup(ui.style())
                    .fill(egui::Color32::from_rgb(90, 35, 35))
                    .show(ui, |ui| {
                        ui.set_max_width(rect.width().min(520.0));
                        ui.colored_label(egui::Color32::from_rgb(255, 220, 220), text);
                    })
            })
            .response;
        if response.interact(egui::Sense::click()).clicked() {
            self.messages.dismiss_notification();
        }
        ui.ctx()
            .request_repaint_after(std::time::Duration::from_millis(50));
    }

    /// The confirmation of "Apply as rest" when undo steps would be lost: Apply, or
    /// Cancel (also Esc or a click outside).
    pub(crate) fn confirm_apply_rest_ui(&mut self, ui: &egui::Ui) {
        if !self.confirm_apply_rest {
            return;
        }
        let steps = self.undo.undo_len() + self.undo.redo_len();
        let mut apply = false;
        let mut cancel = false;
        let modal = egui::Modal::new(egui::Id::new("confirm_apply_rest")).show(ui.ctx(), |ui| {
            ui.heading("Apply as rest?");
            ui.label(format!(
                "The current shape becomes the rest shape and the handles reset. The undo \
                 history ({steps} step{}) is cleared: it cannot be undone.",
                if steps == 1 { "" } else { "s" }
            ));
            ui.horizontal(|ui| {
                apply = ui.button("Apply").clicked();
                cancel = ui.button("Cancel").clicked();
            });
        });
        if apply {
            self.apply_as_rest();
        }
        if apply || cancel || modal.should_close() {
            self.confirm_apply_rest = false;
        }
    }

    fn info_section(&mut self, ui: &mut egui::Ui) {
        if let Some(doc) = &self.doc {
            ui.strong(format!("Mesh: {}", doc.name));
            ui.label(format!(
                "{} vertices, {} triangles",
                doc.vertex_count(),
                doc.triangle_count()
            ));
        }
        ui.label("Drag / middle-drag: orbit · Right/Shift-drag: pan · Wheel: zoom");
        ui.label("Double-click: set pivot · F/Home: frame · .: frame handle");
        ui.label("Shift+1/3/7: front/right/top (Ctrl: opposite) · Shift+F: reset view");
        if !self.messages.is_empty() {
            ui.separator();
            ui.horizontal(|ui| {
                ui.strong("Messages");
                if ui.small_button("Clear").clicked() {
                    self.messages.clear();
                }
            });
            if self.messages.dropped() > 0 {
                ui.weak(format!(
                    "({} older lines dropped; {} kept)",
                    self.messages.dropped(),
                    crate::messages::MAX_LINES
                ));
            }
            let error = ui.visuals().error_fg_color;
            for (mesh, lines) in self.messages.groups() {
                if !mesh.is_empty() {
                    ui.label(egui::RichText::new(mesh).strong().small());
                }
                for (level, msg) in lines {
                    match level {
                        Level::Info => ui.label(msg),
                        Level::Error => ui.colored_label(error, egui::RichText::new(msg).strong()),
                    };
                }
            }
        }
    }
}

/// The SCENE.json name of an iteration method.
fn method_name(method: Method) -> &'static str {
    match method {
        Method::Multilevel => "multilevel",
        Method::Anderson => "anderson",
        Method::LocalGlobal => "local-global",
    }
}
