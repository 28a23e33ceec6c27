//! The solver's Web Worker: runs a [`Driver`] (the live solver with its inbox, outbox
//! and flow control, shared with the native solver thread) on commands from the page and
//! posts its events back. Each slice is one task, so that new commands (a moved handle)
//! are read between slices.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use cactus_live::wire::Wire;
use cactus_live::{Driver, Event};
use wasm_bindgen::prelude::*;

use crate::wire_js;

struct Worker {
    scope: web_sys::DedicatedWorkerGlobalScope,
    driver: RefCell<Driver>,
    /// Schedules the next slice (a message to ourselves: runs after pending commands).
    tick_port: web_sys::MessagePort,
    scheduled: Cell<bool>,
}

impl Worker {
    fn post_all(&self, events: Vec<Event>) {
        for event in &events {
            self.post(event);
        }
    }

    fn post(&self, event: &Event) {
        let result = wire_js::to_js(&Wire::from_event(event))
            .and_then(|(msg, transfer)| self.scope.post_message_with_transfer(&msg, &transfer));
        if let Err(err) = result {
            log::error!("solver worker could not post: {err:?}");
        }
    }

    fn on_command(&self, data: &JsValue) {
        match wire_js::from_js(data).and_then(|w| w.to_command()) {
            Ok(command) => {
                let events = self.driver.borrow_mut().receive(command);
                self.post_all(events);
            }
            Err(message) => self.post(&Event::Failed {
                epoch: cactus_live::ENGINE_FAILED,
                message: format!("bad message to the solver worker: {message}"),
            }),
        }
        self.schedule();
    }

    /// Schedules the next slice when the driver has work.
    fn schedule(&self) {
        if self.driver.borrow().has_work() && !self.scheduled.get() {
            self.scheduled.set(true);
            if self.tick_port.post_message(&JsValue::NULL).is_err() {
                self.scheduled.set(false);
            }
        }
    }

    fn on_tick(&self) {
        self.scheduled.set(false);
        let events = self.driver.borrow_mut().slice();
        self.post_all(events);
        self.schedule();
    }
}

/// Entry point of `solver-worker.js`: handles the messages it queued while the wasm
/// loaded, then every later one.
#[wasm_bindgen]
pub fn worker_main(queued: js_sys::Array) -> Result<(), JsValue> {
    let scope: web_sys::DedicatedWorkerGlobalScope = js_sys::global().dyn_into()?;
    let channel = web_sys::MessageChannel::new()?;
    let worker = Rc::new(Worker {
        scope,
        driver: RefCell::new(Driver::new()),
        tick_port: channel.port1(),
        scheduled: Cell::new(false),
    });

    let w = Rc::clone(&worker);
    let on_tick = Closure::<dyn FnMut(_)>::new(move |_: web_sys::MessageEvent| w.on_tick());
    channel
        .port2()
        .set_onmessage(Some(on_tick.as_ref().unchecked_ref()));
    on_tick.forget();

    let w = Rc::clone(&worker);
    let on_message =
        Closure::<dyn FnMut(_)>::new(move |e: web_sys::MessageEvent| w.on_command(&e.data()));
    worker
        .scope
        .set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    on_message.forget();

    for data in queued.iter() {
        worker.on_command(&data);
    }
    Ok(())
}
