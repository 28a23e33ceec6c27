//! [`Wire`] messages as JavaScript objects `{meta, f64, u32}` with transferable typed
//! arrays, for `postMessage` between the page and the solver's Web Worker.

use cactus_live::wire::Wire;
use wasm_bindgen::{JsCast, JsValue};

/// The message object and the list of buffers to transfer with it.
pub fn to_js(wire: &Wire) -> Result<(JsValue, js_sys::Array), JsValue> {
    let object = js_sys::Object::new();
    let f64s = js_sys::Float64Array::new_with_length(wire.f64s.len() as u32);
    f64s.copy_from(&wire.f64s);
    let u32s = js_sys::Uint32Array::new_with_length(wire.u32s.len() as u32);
    u32s.copy_from(&wire.u32s);
    js_sys::Reflect::set(&object, &"meta".into(), &JsValue::from_str(&wire.meta))?;
    js_sys::Reflect::set(&object, &"f64".into(), &f64s)?;
    js_sys::Reflect::set(&object, &"u32".into(), &u32s)?;
    let transfer = js_sys::Array::of2(&f64s.buffer(), &u32s.buffer());
    Ok((object.into(), transfer))
}

/// Reads a message object back; errors say what is missing.
pub fn from_js(value: &JsValue) -> Result<Wire, String> {
    let get = |key: &str| {
        js_sys::Reflect::get(value, &key.into()).map_err(|_| format!("message without `{key}`"))
    };
    let meta = get("meta")?
        .as_string()
        .ok_or("message `meta` is not a string")?;
    let f64s = get("f64")?
        .dyn_into::<js_sys::Float64Array>()
        .map_err(|_| "message `f64` is not a Float64Array")?
        .to_vec();
    let u32s = get("u32")?
        .dyn_into::<js_sys::Uint32Array>()
        .map_err(|_| "message `u32` is not a Uint32Array")?
        .to_vec();
    Ok(Wire { meta, f64s, u32s })
}
