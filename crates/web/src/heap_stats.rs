//! The live heap of this wasm instance, counted by the global allocator.
//!
//! A wasm memory only grows (`memory.buffer.byteLength` is a high-water mark), so it
//! cannot tell a leak from the allocator asking for one more block once a fragmented
//! heap needs it late in a run. The soak test (`web/tests/soak.test.mjs`) therefore
//! checks the bytes that are allocated and not yet freed, which a leak makes grow and
//! nothing else does: [`heap_live_bytes`]. The page and each worker load their own
//! instance of the module, so each has its own count.
//!
//! The count wraps the system allocator (dlmalloc on `wasm32-unknown-unknown`); it costs
//! one add per allocation and changes no result.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use wasm_bindgen::prelude::*;

/// Bytes handed out by the allocator and not yet freed.
static LIVE_BYTES: AtomicUsize = AtomicUsize::new(0);

/// The system allocator, counting [`LIVE_BYTES`].
struct Counting;

// SAFETY: every call goes to `System` unchanged; only the count is added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc` is passed on.
        let ptr = unsafe { System.alloc(layout) };
        if !ptr.is_null() {
            LIVE_BYTES.fetch_add(layout.size(), Ordering::Relaxed);
        }
        ptr
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        let ptr = unsafe { System.alloc_zeroed(layout) };
        if !ptr.is_null() {
            LIVE_BYTES.fetch_add(layout.size(), Ordering::Relaxed);
        }
        ptr
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from this allocator with `layout`.
        unsafe { System.dealloc(ptr, layout) };
        LIVE_BYTES.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: the caller's contract for `realloc` is passed on.
        let new_ptr = unsafe { System.realloc(ptr, layout, new_size) };
        if !new_ptr.is_null() {
            LIVE_BYTES.fetch_sub(layout.size(), Ordering::Relaxed);
            LIVE_BYTES.fetch_add(new_size, Ordering::Relaxed);
        }
        new_ptr
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Bytes allocated on this instance's heap and not yet freed (a count, not the size of
/// the wasm memory, which also holds free blocks).
#[wasm_bindgen]
pub fn heap_live_bytes() -> f64 {
    LIVE_BYTES.load(Ordering::Relaxed) as f64
}
