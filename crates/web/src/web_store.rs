//! The browser's saved session: IndexedDB, through the small `window.cactusSessionStore`
//! that index.html defines (`load()` → a promise of the bytes or `null`, `save(bytes)`,
//! `clear()`). IndexedDB answers asynchronously, so the stored session is read before the
//! editor starts ([`preload`]) and writes go out without waiting (the browser finishes
//! them off the page's thread).

use std::cell::RefCell;

use cactus_editor::session_restore::SessionStore;
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

/// The page's store object, if index.html defines one.
fn js_store() -> Option<JsValue> {
    let window = web_sys::window()?;
    let store = js_sys::Reflect::get(&window, &"cactusSessionStore".into()).ok()?;
    (!store.is_undefined() && !store.is_null()).then_some(store)
}

fn call(store: &JsValue, name: &str, args: &[&JsValue]) -> Result<JsValue, JsValue> {
    let f: js_sys::Function = js_sys::Reflect::get(store, &name.into())?.dyn_into()?;
    match args {
        [] => f.call0(store),
        [a] => f.call1(store, a),
        _ => Err("too many arguments".into()),
    }
}

/// Reads the stored session before the editor starts: `None` without a store (or an
/// empty one), else the bytes or why they could not be read.
pub async fn preload() -> Option<Result<Vec<u8>, String>> {
    let store = js_store()?;
    let promise: js_sys::Promise = match call(&store, "load", &[]).and_then(|p| p.dyn_into()) {
        Ok(p) => p,
        Err(e) => return Some(Err(format!("{e:?}"))),
    };
    match wasm_bindgen_futures::JsFuture::from(promise).await {
        Ok(v) if v.is_null() || v.is_undefined() => None,
        Ok(v) => Some(Ok(js_sys::Uint8Array::new(&v).to_vec())),
        Err(e) => Some(Err(e
            .as_string()
            .unwrap_or_else(|| "IndexedDB refused to read".into()))),
    }
}

/// The session in IndexedDB; see the module docs.
pub struct WebStore {
    store: JsValue,
    preloaded: RefCell<Option<Result<Vec<u8>, String>>>,
}

impl WebStore {
    /// The page's store with what [`preload`] read; `None` without one.
    pub fn new(preloaded: Option<Result<Vec<u8>, String>>) -> Option<Self> {
        Some(Self {
            store: js_store()?,
            preloaded: RefCell::new(preloaded),
        })
    }
}

impl SessionStore for WebStore {
    fn load(&self) -> Option<Result<Vec<u8>, String>> {
        self.preloaded.borrow_mut().take()
    }

    fn save(&self, bytes: Vec<u8>) {
        let array = js_sys::Uint8Array::from(&bytes[..]);
        if let Err(e) = call(&self.store, "save", &[&array]) {
            log::warn!("could not save the session: {e:?}");
        }
    }

    fn clear(&self) {
        let _ = call(&self.store, "clear", &[]);
    }
}
