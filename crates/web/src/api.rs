//! `window.cactus`: drive and read the editor from JavaScript (tests, embedding pages).
//!
//! Screen points are CSS pixels of the page: the editor's points plus the canvas offset.

use cactus_editor::EditorHandle;
use wasm_bindgen::prelude::*;

/// The object behind `window.cactus`.
#[wasm_bindgen]
pub struct CactusApi {
    handle: EditorHandle,
    canvas: web_sys::HtmlCanvasElement,
    // Kept alive with the API so the app keeps running.
    _runner: eframe::WebRunner,
}

impl CactusApi {
    /// Wraps the editor handle, its canvas and its runner.
    pub fn new(
        handle: EditorHandle,
        canvas: web_sys::HtmlCanvasElement,
        runner: eframe::WebRunner,
    ) -> Self {
        Self {
            handle,
            canvas,
            _runner: runner,
        }
    }

    fn page_point(&self, p: [f32; 2]) -> [f64; 2] {
        let r = self.canvas.get_bounding_client_rect();
        [r.left() + f64::from(p[0]), r.top() + f64::from(p[1])]
    }
}

fn json(value: &serde_json::Value) -> Result<JsValue, JsValue> {
    js_sys::JSON::parse(&value.to_string())
}

/// `value` as a string, else an error saying `what` must be one. wasm-bindgen's own
/// conversion of a `String` argument trusts the page: a number or an object there
/// reached the wasm allocator with a pointer it never gave out, and trapped.
fn string_arg(value: &JsValue, what: &str) -> Result<String, String> {
    value.as_string().ok_or_else(|| {
        let kind = value.js_typeof().as_string().unwrap_or_default();
        format!("{what} must be a string, not a value of type {kind}")
    })
}

/// What `setScene` says about a value `JSON.stringify` has no text for.
const NO_JSON: &str =
    "setScene: the scene must be a JSON object, not undefined, a function or a symbol";

fn settled(result: Result<(), String>) -> js_sys::Promise {
    match result {
        Ok(()) => js_sys::Promise::resolve(&JsValue::UNDEFINED),
        Err(e) => js_sys::Promise::reject(&js_sys::Error::new(&e).into()),
    }
}

#[wasm_bindgen]
impl CactusApi {
    /// The graphics backend: `"webgpu"` or `"webgl2"`.
    pub fn backend(&self) -> String {
        self.handle.with(|e| e.backend().name.clone())
    }

    /// Number of vertices of the loaded mesh.
    #[wasm_bindgen(js_name = vertexCount)]
    pub fn vertex_count(&self) -> u32 {
        self.handle.with(|e| e.vertex_count() as u32)
    }

    /// Counters: `{backend, adapter, mesh, vertices, triangles, uiFrames, gpuFrames,
    /// lastUiMs, maxUiMs, tool, brushRadius, viewport: [x, y, w, h]}`.
    pub fn stats(&self) -> Result<JsValue, JsValue> {
        json(&self.handle.with(|e| e.stats_json()))
    }

    /// The file being parsed (picked or dropped: in the parser worker), if any:
    /// `{name, progress}` with the fraction read, or `null`.
    #[wasm_bindgen(js_name = pendingOpen)]
    pub fn pending_open(&self) -> Result<JsValue, JsValue> {
        json(&self.handle.with(|e| {
            e.pending_open()
                .map(|name| {
                    serde_json::json!({
                        "name": name,
                        "progress": e.pending_open_progress().unwrap_or(0.0),
                    })
                })
                .unwrap_or(serde_json::Value::Null)
        }))
    }

    /// Loads a mesh file from bytes; resolves when loaded, rejects with the reason.
    #[wasm_bindgen(js_name = loadMesh)]
    pub fn load_mesh(&self, name: JsValue, bytes: &[u8]) -> js_sys::Promise {
        settled(
            string_arg(&name, "loadMesh: the file name")
                .and_then(|name| self.handle.with(|e| e.load_mesh_bytes(&name, bytes))),
        )
    }

    /// Loads a bundled demo (`cactus`, `bar`, `spiky-plane`, `blob`) with its default
    /// scene.
    #[wasm_bindgen(js_name = loadDemo)]
    pub fn load_demo(&self, name: JsValue) -> js_sys::Promise {
        settled(
            string_arg(&name, "loadDemo: the demo name")
                .and_then(|name| self.handle.with(|e| e.load_demo(&name))),
        )
    }

    /// Current positions, xyz per vertex (model units).
    pub fn positions(&self) -> js_sys::Float32Array {
        let flat: Vec<f32> = self.handle.with(|e| {
            e.doc()
                .map(|d| d.cur_pos_f32().iter().flatten().copied().collect())
                .unwrap_or_default()
        });
        js_sys::Float32Array::from(&flat[..])
    }

    /// Current positions at full precision, xyz per vertex (model units): the solver's
    /// f64 values, for exact comparisons.
    #[wasm_bindgen(js_name = positions64)]
    pub fn positions64(&self) -> js_sys::Float64Array {
        let flat: Vec<f64> = self.handle.with(|e| {
            e.doc()
                .map(|d| d.cur_pos.iter().flatten().copied().collect())
                .unwrap_or_default()
        });
        js_sys::Float64Array::from(&flat[..])
    }

    /// The saved session offered at start-up, `{mesh, vertices, triangles}`, or `null`.
    #[wasm_bindgen(js_name = restoreOffer)]
    pub fn restore_offer(&self) -> Result<JsValue, JsValue> {
        json(&self.handle.with(|e| {
            e.restore_offer().map_or(serde_json::Value::Null, |s| {
                serde_json::json!({
                    "mesh": s.mesh_name,
                    "vertices": s.rest_pos.len(),
                    "triangles": s.triangles.len(),
                })
            })
        }))
    }

    /// Answers the start-up offer: `true` restores the saved session (as the dialog's
    /// Restore), `false` starts clean and forgets it. Throws with the reason when a restore
    /// fails.
    #[wasm_bindgen(js_name = answerRestoreOffer)]
    pub fn answer_restore_offer(&self, restore: bool) -> Result<(), JsValue> {
        self.handle
            .with(|e| e.answer_restore_offer(restore))
            .map_err(|e| JsValue::from_str(&e))
    }

    /// The current SCENE.json object.
    pub fn scene(&self) -> Result<JsValue, JsValue> {
        let text = self.handle.with(|e| e.scene().to_json_pretty());
        js_sys::JSON::parse(&text)
    }

    /// Replaces the scene (undoable). Throws with the reason if it does not fit the mesh.
    #[wasm_bindgen(js_name = setScene)]
    pub fn set_scene(&self, scene: JsValue) -> Result<(), JsValue> {
        let text = js_sys::JSON::stringify(&scene)?
            .as_string()
            .ok_or_else(|| js_sys::Error::new(NO_JSON))?;
        self.handle
            .with(|e| e.load_scene_json(&text))
            .map_err(|e| js_sys::Error::new(&e).into())
    }

    /// `[x, y]` in page CSS pixels of vertex `i`, or null when it is hidden or off-view.
    #[wasm_bindgen(js_name = projectVertex)]
    pub fn project_vertex(&self, i: u32) -> JsValue {
        match self.handle.with(|e| e.project_vertex(i)) {
            Some(p) => {
                let [x, y] = self.page_point(p);
                js_sys::Array::of2(&x.into(), &y.into()).into()
            }
            None => JsValue::NULL,
        }
    }

    /// Page points of the active gizmo: `{center, translate: {x, y, z}, rotate: {x, y, z}}`,
    /// each `[px, py]`: the gizmo's centre, a point near the tip of each translate arrow
    /// and a grabbable point on each rotation ring; null without an active handle.
    #[wasm_bindgen(js_name = gizmoPoints)]
    pub fn gizmo_points(&self) -> Result<JsValue, JsValue> {
        let Some(points) = self.handle.with(|e| e.gizmo_points()) else {
            return Ok(JsValue::NULL);
        };
        let pt = |p: [f32; 2]| self.page_point(p);
        json(&serde_json::json!({
            "center": pt(points.center),
            "translate": {"x": pt(points.translate[0]), "y": pt(points.translate[1]), "z": pt(points.translate[2])},
            "rotate": {"x": pt(points.rotate[0]), "y": pt(points.rotate[1]), "z": pt(points.rotate[2])},
        }))
    }

    /// Energy of every iteration the plot keeps (the last edits, bounded; see
    /// `cactus_editor::energy_history`), edits concatenated in order.
    #[wasm_bindgen(js_name = energyHistory)]
    pub fn energy_history(&self) -> js_sys::Float64Array {
        let e = self.handle.with(|e| e.session().history().all_energies());
        js_sys::Float64Array::from(&e[..])
    }

    /// Whether there are edits that were not exported or saved as a scene (the page's
    /// `beforeunload` asks before closing then; the session itself is kept in IndexedDB).
    #[wasm_bindgen(js_name = hasUnexportedWork)]
    pub fn has_unexported_work(&self) -> bool {
        self.handle.with(|e| e.has_unexported_work())
    }

    /// Applies the loaded demo's suggested first move (one undo step). Returns
    /// `{description, maxRmsEdgeError}` (the RMS edge error it stays below once settled,
    /// with no flipped triangle), or `null` when no demo is loaded.
    #[wasm_bindgen(js_name = trySuggestedMove)]
    pub fn try_suggested_move(&self) -> Result<JsValue, JsValue> {
        let m = self.handle.with(|e| e.try_suggested_move());
        json(&m.map_or(serde_json::Value::Null, |m| {
            serde_json::json!({
                "description": m.description,
                "maxRmsEdgeError": m.max_rms_edge_error,
            })
        }))
    }

    /// The solver's state: see `Editor::solver_state_json` (`status`, `method`,
    /// `converged` only when the stopping rule held, `capped`, `gradientNorm`, …).
    #[wasm_bindgen(js_name = solverState)]
    pub fn solver_state(&self) -> Result<JsValue, JsValue> {
        json(&self.handle.with(|e| e.solver_state_json()))
    }

    /// The Messages panel, oldest first: `[{level: "info" | "error", text}]` (load and
    /// parse errors, repairs, solver problems).
    pub fn messages(&self) -> Result<JsValue, JsValue> {
        json(&self.handle.with(|e| {
            serde_json::Value::Array(
                e.messages()
                    .iter()
                    .map(|(level, text)| {
                        serde_json::json!({
                            "level": match level {
                                cactus_editor::editor::Level::Info => "info",
                                cactus_editor::editor::Level::Error => "error",
                            },
                            "text": text,
                        })
                    })
                    .collect(),
            )
        }))
    }
}
