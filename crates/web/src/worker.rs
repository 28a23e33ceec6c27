//! The solver's Web Worker: runs a [`LiveSolver`] on commands from the page and posts
//! its events back. Iterations run in slices, one task each, so that new commands (a
//! moved handle) are read between slices. Progress goes through an [`Outbox`]: one
//! merged message per acknowledgement from the page, however far the solver runs ahead.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use cactus_live::wire::Wire;
use cactus_live::{Command, Event, LiveSolver, Outbox};
use wasm_bindgen::prelude::*;

use crate::wire_js;

/// How long the worker iterates before it posts the shape, ms.
pub const SLICE_MS: f64 = 12.0;

/// Slices the worker runs past the last one the page acknowledged. A page that draws
/// slowly (software rendering on the same CPU) then gets the CPU back instead of
/// competing with a solver whose results it cannot show yet.
pub const MAX_SLICES_AHEAD: u32 = 4;

struct Worker {
    scope: web_sys::DedicatedWorkerGlobalScope,
    live: RefCell<LiveSolver>,
    outbox: RefCell<Outbox>,
    /// Commands received and not yet applied (applied, coalesced, at the next slice).
    inbox: RefCell<Vec<Command>>,
    /// Schedules the next slice (a message to ourselves: runs after pending commands).
    tick_port: web_sys::MessagePort,
    scheduled: Cell<bool>,
    /// Slices run since the page last acknowledged.
    ahead: Cell<u32>,
}

impl Worker {
    /// Queues an event and posts whatever the outbox lets through.
    fn send(&self, event: Option<Event>) {
        let events = {
            let mut outbox = self.outbox.borrow_mut();
            if let Some(event) = event {
                outbox.push(event);
            }
            outbox.take()
        };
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
        let command = wire_js::from_js(data).and_then(|w| w.to_command());
        match command {
            Ok(Command::Ack) => {
                self.ahead.set(0);
                self.outbox.borrow_mut().ack();
                self.send(None);
            }
            Ok(command) => self.inbox.borrow_mut().push(command),
            Err(message) => self.post(&Event::Failed {
                epoch: cactus_live::ENGINE_FAILED,
                message: format!("bad message to the solver worker: {message}"),
            }),
        }
        self.schedule();
    }

    /// Schedules the next slice when there are commands to apply or iterations to run
    /// (and the page is not too far behind).
    fn schedule(&self) {
        let work = !self.inbox.borrow().is_empty()
            || (self.ahead.get() < MAX_SLICES_AHEAD && !self.live.borrow().is_idle());
        if work && !self.scheduled.get() {
            self.scheduled.set(true);
            if self.tick_port.post_message(&JsValue::NULL).is_err() {
                self.scheduled.set(false);
            }
        }
    }

    fn on_tick(&self) {
        self.scheduled.set(false);
        let commands = std::mem::take(&mut *self.inbox.borrow_mut());
        for command in cactus_live::coalesce(commands) {
            let event = self.live.borrow_mut().handle(command);
            self.send(event);
        }
        if self.ahead.get() >= MAX_SLICES_AHEAD {
            return;
        }
        let event = self.live.borrow_mut().pump(SLICE_MS);
        if matches!(event, Some(Event::Progress(_))) {
            self.ahead.set(self.ahead.get() + 1);
        }
        self.send(event);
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
        live: RefCell::new(LiveSolver::new()),
        outbox: RefCell::new(Outbox::default()),
        inbox: RefCell::new(Vec::new()),
        tick_port: channel.port1(),
        scheduled: Cell::new(false),
        ahead: Cell::new(0),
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
