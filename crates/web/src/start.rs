//! The wasm entry point.

use std::cell::RefCell;
use std::rc::Rc;

use cactus_editor::{CactusApp, EditorHandle};
use wasm_bindgen::prelude::*;

use crate::api::CactusApi;
use crate::platform::WebPlatform;
use crate::worker_engine::WorkerEngine;

/// How long to wait for the first rendered frame before giving up, ms.
const FIRST_FRAME_TIMEOUT_MS: f64 = 30_000.0;

/// Starts the editor on the canvas with id `canvas_id`.
///
/// Resolves once the first frame has been rendered and `window.cactus` is defined.
/// Rejects with a readable message when no graphics backend works.
#[wasm_bindgen]
pub async fn start(canvas_id: String) -> Result<(), JsValue> {
    // Ignore the error: a second start() on the same page keeps the first logger.
    let _ = eframe::WebLogger::init(log::LevelFilter::Info);
    let window = web_sys::window().ok_or("no window")?;
    let document = window.document().ok_or("no document")?;
    let canvas: web_sys::HtmlCanvasElement = document
        .get_element_by_id(&canvas_id)
        .ok_or_else(|| format!("no element with id `{canvas_id}`"))?
        .dyn_into::<web_sys::HtmlCanvasElement>()
        .map_err(|_| format!("`{canvas_id}` is not a canvas"))?;

    // The saved session, read before the editor starts (IndexedDB answers later).
    let saved = crate::web_store::preload().await;
    let slot: Rc<RefCell<Option<EditorHandle>>> = Rc::new(RefCell::new(None));
    let slot_in = Rc::clone(&slot);
    let runner = eframe::WebRunner::new();
    runner
        .start(
            canvas.clone(),
            eframe::WebOptions::default(),
            Box::new(move |cc| {
                let app = CactusApp::new(cc)?;
                let handle = app.handle();
                let platform = WebPlatform {
                    handle: Rc::clone(&slot_in),
                };
                handle.with(|e| e.set_platform(Box::new(platform)));
                if let Some(store) = crate::web_store::WebStore::new(saved) {
                    handle.with(|e| e.set_session_store(Box::new(store)));
                }
                install_worker(&handle, &cc.egui_ctx);
                *slot_in.borrow_mut() = Some(handle);
                Ok(Box::new(app) as Box<dyn eframe::App>)
            }),
        )
        .await
        .map_err(|e| {
            JsValue::from_str(&format!(
                "the editor could not start its graphics (WebGPU or WebGL2): {}",
                e.as_string().unwrap_or_else(|| format!("{e:?}"))
            ))
        })?;
    let handle = slot
        .borrow()
        .clone()
        .ok_or("the editor did not start (no app was created)")?;

    let started = js_sys::Date::now();
    while handle.with(|e| e.gpu_frames()) == 0 {
        if let Some(err) = runner.panic_summary() {
            return Err(JsValue::from_str(&format!(
                "the editor crashed: {}",
                err.message()
            )));
        }
        if js_sys::Date::now() - started > FIRST_FRAME_TIMEOUT_MS {
            return Err("no frame was rendered within 30 s".into());
        }
        sleep_ms(&window, 20).await?;
    }
    let api = CactusApi::new(handle, canvas, runner);
    js_sys::Reflect::set(&window, &"cactus".into(), &JsValue::from(api))?;
    Ok(())
}

/// Installs the mesh parser's worker, and moves the solver into a Web Worker unless the
/// page URL asks for `solver=inline`; when no worker starts, the solver stays on the
/// main thread and says so.
fn install_worker(handle: &EditorHandle, ctx: &egui::Context) {
    // Picked and dropped meshes parse in a worker of their own, whatever the solver does.
    let parse_ctx = ctx.clone();
    handle.with(|e| {
        e.set_parser(Box::new(crate::parser_worker::WorkerParser::new(
            move || parse_ctx.request_repaint(),
        )))
    });
    let inline = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .is_some_and(|q| q.contains("solver=inline"));
    if inline {
        log::info!("solver: inline (main thread), as the URL asks");
        return;
    }
    let ctx = ctx.clone();
    match WorkerEngine::start(move || ctx.request_repaint()) {
        Ok(engine) => handle.with(|e| e.set_engine(Box::new(engine))),
        Err(err) => log::warn!("no solver worker ({err:?}); solving on the main thread"),
    }
}

async fn sleep_ms(window: &web_sys::Window, ms: i32) -> Result<(), JsValue> {
    let promise = js_sys::Promise::new(&mut |resolve, _reject| {
        let _ = window.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms);
    });
    wasm_bindgen_futures::JsFuture::from(promise)
        .await
        .map(|_| ())
}
