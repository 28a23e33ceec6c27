//! File dialogs in the browser: a file picker for opening, a download for saving.

use std::cell::RefCell;
use std::rc::Rc;

use cactus_editor::{EditorHandle, FileKind, Platform};
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

/// The browser's file dialogs; opened files go to the editor through its handle.
pub struct WebPlatform {
    /// Filled in once the app exists.
    pub handle: Rc<RefCell<Option<EditorHandle>>>,
}

impl Platform for WebPlatform {
    fn request_open(&self, kind: FileKind) {
        let slot = Rc::clone(&self.handle);
        if let Err(e) = open_picker(kind, slot) {
            log::error!("file picker: {e:?}");
        }
    }

    fn read_dropped(&self, file: egui::DroppedFileHandle) {
        let slot = Rc::clone(&self.handle);
        wasm_bindgen_futures::spawn_local(async move {
            let name = file
                .path()
                .file_name()
                .map_or_else(|| "dropped".to_string(), |n| n.to_string_lossy().into());
            let bytes = file.bytes_async().await;
            let Some(handle) = slot.borrow().clone() else {
                return;
            };
            match bytes {
                Ok(bytes) => handle.with(|e| e.open_bytes(&name, &bytes)),
                Err(err) => handle.with(|e| {
                    e.push_message(
                        cactus_editor::editor::Level::Error,
                        format!("could not read the dropped file {name}: {err}"),
                    )
                }),
            }
        });
    }

    fn save(&self, name: &str, bytes: &[u8]) -> Result<Option<String>, String> {
        download(name, bytes).map_err(|e| format!("download of {name} failed: {e:?}"))?;
        Ok(Some(format!("{name} (download)")))
    }
}

fn open_picker(kind: FileKind, slot: Rc<RefCell<Option<EditorHandle>>>) -> Result<(), JsValue> {
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let input: web_sys::HtmlInputElement = document.create_element("input")?.dyn_into()?;
    input.set_type("file");
    input.set_accept(match kind {
        FileKind::Mesh => ".obj,.off,.ply,.stl,.gz",
        FileKind::Scene => ".json",
    });
    let input_in = input.clone();
    let onchange = Closure::once(move || {
        let Some(file) = input_in.files().and_then(|f| f.get(0)) else {
            return;
        };
        wasm_bindgen_futures::spawn_local(async move {
            let name = file.name();
            let buffer = wasm_bindgen_futures::JsFuture::from(file.array_buffer()).await;
            let Some(handle) = slot.borrow().clone() else {
                return;
            };
            match buffer {
                Ok(buf) => {
                    let bytes = js_sys::Uint8Array::new(&buf).to_vec();
                    handle.with(|e| e.open_bytes(&name, &bytes));
                }
                Err(err) => log::error!("could not read {name}: {err:?}"),
            }
        });
    });
    input.set_onchange(Some(onchange.as_ref().unchecked_ref()));
    onchange.forget();
    input.click();
    Ok(())
}

fn download(name: &str, bytes: &[u8]) -> Result<(), JsValue> {
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let array = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes).into());
    let blob = web_sys::Blob::new_with_u8_array_sequence(&array)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob)?;
    let a: web_sys::HtmlAnchorElement = document.create_element("a")?.dyn_into()?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    web_sys::Url::revoke_object_url(&url)?;
    Ok(())
}
