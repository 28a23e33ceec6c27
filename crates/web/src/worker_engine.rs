//! The page's side of the solver's Web Worker: a [`SolveEngine`] that posts commands
//! to the worker and collects its events, so the main thread never runs a
//! factorization or an iteration.

use std::cell::RefCell;
use std::rc::Rc;

use cactus_editor::engine::SolveEngine;
use cactus_live::wire::Wire;
use cactus_live::{Command, Event};
use wasm_bindgen::prelude::*;

use crate::wire_js;

/// The worker's script, next to `index.html` (it instantiates this same wasm module,
/// which the page posts to it).
pub const WORKER_SCRIPT: &str = "./solver-worker.js";

/// A solver in a Web Worker; see the module docs.
pub struct WorkerEngine {
    worker: web_sys::Worker,
    inbox: Rc<RefCell<Vec<Event>>>,
    _on_message: Closure<dyn FnMut(web_sys::MessageEvent)>,
    _on_error: Closure<dyn FnMut(web_sys::ErrorEvent)>,
}

impl WorkerEngine {
    /// Starts the worker; `wake` runs on the main thread after every event (e.g. an
    /// egui repaint request).
    pub fn start(wake: impl Fn() + 'static) -> Result<Self, JsValue> {
        let options = web_sys::WorkerOptions::new();
        options.set_type(web_sys::WorkerType::Module);
        options.set_name("cactus-solver");
        let worker = web_sys::Worker::new_with_options(WORKER_SCRIPT, &options)?;
        // The first message is this page's compiled module: the worker instantiates it
        // instead of downloading and compiling it a second time.
        worker.post_message(&wasm_bindgen::module())?;
        let inbox: Rc<RefCell<Vec<Event>>> = Rc::default();
        let wake = Rc::new(wake);

        let (inbox_in, wake_in) = (Rc::clone(&inbox), Rc::clone(&wake));
        let on_message = Closure::<dyn FnMut(_)>::new(move |e: web_sys::MessageEvent| {
            let event = wire_js::from_js(&e.data())
                .and_then(|w| w.to_event())
                .unwrap_or_else(|message| Event::Failed {
                    epoch: cactus_live::ENGINE_FAILED,
                    message: format!("bad message from the solver worker: {message}"),
                });
            inbox_in.borrow_mut().push(event);
            wake_in();
        });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));

        let (inbox_in, wake_in) = (Rc::clone(&inbox), wake);
        let on_error = Closure::<dyn FnMut(_)>::new(move |e: web_sys::ErrorEvent| {
            log::error!("solver worker: {}", e.message());
            inbox_in.borrow_mut().push(Event::Failed {
                epoch: cactus_live::ENGINE_FAILED,
                message: format!(
                    "the solver worker stopped ({}); save the scene and reload the page",
                    e.message()
                ),
            });
            wake_in();
        });
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        Ok(Self {
            worker,
            inbox,
            _on_message: on_message,
            _on_error: on_error,
        })
    }
}

impl SolveEngine for WorkerEngine {
    fn send(&mut self, command: Command) {
        let result = wire_js::to_js(&Wire::from_command(&command))
            .and_then(|(msg, transfer)| self.worker.post_message_with_transfer(&msg, &transfer));
        if let Err(err) = result {
            self.inbox.borrow_mut().push(Event::Failed {
                epoch: cactus_live::ENGINE_FAILED,
                message: format!("could not reach the solver worker: {err:?}"),
            });
        }
    }

    fn poll(&mut self, _budget_ms: Option<f64>) -> Vec<Event> {
        let events = std::mem::take(&mut *self.inbox.borrow_mut());
        if events.iter().any(|e| matches!(e, Event::Progress(_))) {
            // Applied once this frame's tick returns: the worker may send the next one.
            self.send(Command::Ack);
        }
        events
    }

    fn is_inline(&self) -> bool {
        false
    }

    fn name(&self) -> &'static str {
        "web worker"
    }
}

impl Drop for WorkerEngine {
    fn drop(&mut self) {
        self.worker.terminate();
    }
}
