//! The page's side of the mesh parser's Web Worker: a [`MeshParser`] that posts each
//! file to a worker (`parser-worker.js`, this same wasm module) and collects its
//! progress and its mesh, so that the page keeps drawing while a large file loads. A
//! worker parses one file and is then terminated (its wasm memory, which holds the
//! parse's peak, is freed with it); the next file starts a new one.

use std::cell::RefCell;
use std::rc::Rc;

use cactus_editor::mesh_parser::{MeshParser, ParseUpdate, ParsedMesh};
use cactus_mesh::TriMesh;
use wasm_bindgen::prelude::*;

/// The worker's script, next to `index.html`.
pub const PARSER_SCRIPT: &str = "./parser-worker.js";

type Inbox = Rc<RefCell<Vec<(u32, ParseUpdate)>>>;

/// A running worker and its handlers (dropped with it).
struct Running {
    worker: web_sys::Worker,
    _on_message: Closure<dyn FnMut(web_sys::MessageEvent)>,
    _on_error: Closure<dyn FnMut(web_sys::ErrorEvent)>,
}

impl Drop for Running {
    fn drop(&mut self) {
        self.worker.terminate();
    }
}

/// Parses in a Web Worker; see the module docs.
pub struct WorkerParser {
    wake: Rc<dyn Fn()>,
    inbox: Inbox,
    running: Option<Running>,
    /// The current parse's id; updates of older ones are dropped.
    id: u32,
}

impl WorkerParser {
    /// A parser whose `wake` runs on the main thread after every update (e.g. an egui
    /// repaint request). No worker starts before the first file.
    pub fn new(wake: impl Fn() + 'static) -> Self {
        Self {
            wake: Rc::new(wake),
            inbox: Rc::default(),
            running: None,
            id: 0,
        }
    }

    fn spawn(&self) -> Result<Running, JsValue> {
        let options = web_sys::WorkerOptions::new();
        options.set_type(web_sys::WorkerType::Module);
        options.set_name("cactus-parser");
        let worker = web_sys::Worker::new_with_options(PARSER_SCRIPT, &options)?;
        worker.post_message(&wasm_bindgen::module())?;
        let (inbox, wake) = (Rc::clone(&self.inbox), Rc::clone(&self.wake));
        let on_message = Closure::<dyn FnMut(_)>::new(move |e: web_sys::MessageEvent| {
            let (id, update) = decode(&e.data());
            inbox.borrow_mut().push((id, update));
            wake();
        });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        let (inbox, wake, id) = (Rc::clone(&self.inbox), Rc::clone(&self.wake), self.id);
        let on_error = Closure::<dyn FnMut(_)>::new(move |e: web_sys::ErrorEvent| {
            log::error!("parser worker: {}", e.message());
            let message = format!("the parser worker stopped ({})", e.message());
            inbox
                .borrow_mut()
                .push((id, ParseUpdate::Done(Err(message))));
            wake();
        });
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        Ok(Running {
            worker,
            _on_message: on_message,
            _on_error: on_error,
        })
    }
}

/// A worker's message as `(id, update)`; a garbled one is a failed parse.
fn decode(data: &JsValue) -> (u32, ParseUpdate) {
    let get = |k: &str| js_sys::Reflect::get(data, &k.into()).unwrap_or(JsValue::UNDEFINED);
    let id = get("id").as_f64().map_or(u32::MAX, |v| v as u32);
    if let Some(f) = get("progress").as_f64() {
        return (id, ParseUpdate::Progress(f));
    }
    if let Some(message) = get("error").as_string() {
        return (id, ParseUpdate::Done(Err(message)));
    }
    let mesh = (|| {
        // One copy each, straight into the mesh's arrays.
        let flat = get("positions").dyn_into::<js_sys::Float64Array>().ok()?;
        let mut positions = vec![[0.0f64; 3]; flat.length() as usize / 3];
        if positions.len() * 3 != flat.length() as usize {
            return None;
        }
        flat.copy_to(positions.as_flattened_mut());
        let flat = get("triangles").dyn_into::<js_sys::Uint32Array>().ok()?;
        let mut triangles = vec![[0u32; 3]; flat.length() as usize / 3];
        if triangles.len() * 3 != flat.length() as usize {
            return None;
        }
        flat.copy_to(triangles.as_flattened_mut());
        let report = js_sys::Array::from(&get("report"))
            .iter()
            .filter_map(|l| l.as_string())
            .collect();
        Some(ParsedMesh {
            mesh: TriMesh {
                positions,
                triangles,
            },
            report_lines: report,
        })
    })();
    let done = mesh.ok_or_else(|| "a garbled message from the parser worker".to_string());
    (id, ParseUpdate::Done(done))
}

impl MeshParser for WorkerParser {
    fn start(&mut self, name: &str, bytes: Vec<u8>) {
        self.id = self.id.wrapping_add(1);
        // A new worker per file: the last one (and any parse it still runs) goes.
        self.running = None;
        let posted = self.spawn().and_then(|running| {
            let msg = js_sys::Object::new();
            let data = js_sys::Uint8Array::from(&bytes[..]);
            js_sys::Reflect::set(&msg, &"id".into(), &self.id.into())?;
            js_sys::Reflect::set(&msg, &"name".into(), &name.into())?;
            js_sys::Reflect::set(&msg, &"bytes".into(), &data)?;
            let transfer = js_sys::Array::of1(&data.buffer());
            running.worker.post_message_with_transfer(&msg, &transfer)?;
            self.running = Some(running);
            Ok(())
        });
        if let Err(err) = posted {
            // No worker: parse here, as the inline parser would.
            log::warn!("no parser worker ({err:?}); parsing on the main thread");
            let done = cactus_editor::mesh_parser::parse(name, &bytes);
            self.inbox
                .borrow_mut()
                .push((self.id, ParseUpdate::Done(done)));
        }
    }

    fn poll(&mut self) -> Vec<ParseUpdate> {
        let id = self.id;
        let updates: Vec<ParseUpdate> = std::mem::take(&mut *self.inbox.borrow_mut())
            .into_iter()
            .filter(|(i, _)| *i == id)
            .map(|(_, u)| u)
            .collect();
        if updates.iter().any(|u| matches!(u, ParseUpdate::Done(_))) {
            self.running = None;
        }
        updates
    }

    fn name(&self) -> &'static str {
        "web worker"
    }
}
