//! The mesh parser's Web Worker (`parser-worker.js`): parses a picked or dropped file
//! off the page's thread and posts progress, then the mesh, back. Messages:
//! - in: `{id, name, bytes: Uint8Array}`;
//! - out: `{id, progress}` (the fraction read, about once per MiB), then
//!   `{id, positions: Float64Array, triangles: Uint32Array, report: [string]}` or
//!   `{id, error}`; the arrays are transferred, not copied.

use wasm_bindgen::prelude::*;

fn set(obj: &js_sys::Object, key: &str, value: &JsValue) {
    // Setting a property of a fresh plain object cannot fail.
    let _ = js_sys::Reflect::set(obj, &key.into(), value);
}

/// Parses one message's file and posts the outcome.
fn on_message(scope: &web_sys::DedicatedWorkerGlobalScope, data: &JsValue) {
    let get = |k: &str| js_sys::Reflect::get(data, &k.into()).unwrap_or(JsValue::UNDEFINED);
    let id = get("id");
    let name = get("name").as_string().unwrap_or_default();
    let bytes = get("bytes")
        .dyn_into::<js_sys::Uint8Array>()
        .map(|b| b.to_vec());
    let out = js_sys::Object::new();
    set(&out, "id", &id);
    let transfer = js_sys::Array::new();
    let result = match bytes {
        Err(_) => Err(format!("{name}: the parser worker got no bytes")),
        Ok(bytes) => {
            let limits = cactus_mesh::Limits::from_env().map_err(|e| format!("{name}: {e}"));
            limits.and_then(|limits| {
                let mut report = |fraction: f64| {
                    let msg = js_sys::Object::new();
                    set(&msg, "id", &id);
                    set(&msg, "progress", &fraction.into());
                    let _ = scope.post_message(&msg);
                };
                cactus_mesh::load_bytes_with_progress(&name, &bytes, &limits, &mut report)
                    .map_err(|e| format!("{name}: {e}"))
            })
        }
    };
    match result {
        Ok(loaded) => {
            let flat: Vec<f64> = loaded.mesh.positions.iter().flatten().copied().collect();
            let positions = js_sys::Float64Array::from(&flat[..]);
            let tris: Vec<u32> = loaded.mesh.triangles.iter().flatten().copied().collect();
            let triangles = js_sys::Uint32Array::from(&tris[..]);
            let report: js_sys::Array = loaded
                .report
                .summary_lines()
                .iter()
                .map(|l| JsValue::from_str(l))
                .collect();
            transfer.push(&positions.buffer());
            transfer.push(&triangles.buffer());
            set(&out, "positions", &positions);
            set(&out, "triangles", &triangles);
            set(&out, "report", &report);
        }
        Err(message) => set(&out, "error", &message.into()),
    }
    if let Err(err) = scope.post_message_with_transfer(&out, &transfer) {
        log::error!("parser worker could not post: {err:?}");
    }
}

/// Entry point of `parser-worker.js`: parses the messages it queued while the wasm
/// loaded, then every later one.
#[wasm_bindgen]
pub fn parser_main(queued: js_sys::Array) -> Result<(), JsValue> {
    let scope: web_sys::DedicatedWorkerGlobalScope = js_sys::global().dyn_into()?;
    let s = scope.clone();
    let handler =
        Closure::<dyn FnMut(_)>::new(move |e: web_sys::MessageEvent| on_message(&s, &e.data()));
    scope.set_onmessage(Some(handler.as_ref().unchecked_ref()));
    handler.forget();
    for data in queued.iter() {
        on_message(&scope, &data);
    }
    Ok(())
}
