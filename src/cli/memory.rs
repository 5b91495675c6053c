//! A hard memory cap for `--memory-limit`: a counting global allocator.
//!
//! The search polls the resident size and stops cleanly at the limit, but between two polls a
//! single allocation (a hash table doubling) can overshoot it. So the binary's allocator also
//! counts live heap bytes, and an allocation that would take the heap past the cap ends the
//! process at once with Fast Downward's out-of-memory code, 22, as Fast Downward does when `new`
//! fails under its limit.

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The allocator: the system's, with live bytes counted against [`set_limit`]'s cap.
pub struct CappedAllocator;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static CAP: AtomicUsize = AtomicUsize::new(usize::MAX);

/// Caps the process's resident memory at `mib`: the heap may grow to the limit less what the
/// process already holds outside the heap (code, stacks).
pub fn set_limit(mib: u64) {
    let limit = (mib as usize).saturating_mul(1 << 20);
    let live = LIVE.load(Ordering::Relaxed);
    let resident = apf_pddl::search::resident_kib().map_or(live, |kib| kib as usize * 1024);
    let outside_heap = resident.saturating_sub(live);
    CAP.store(limit.saturating_sub(outside_heap), Ordering::Relaxed);
}

#[cold]
fn out_of_memory() -> ! {
    // Stderr is unbuffered: this writes without allocating.
    let _ = std::io::stderr().write_all(b"memory limit reached (allocation refused)\n");
    std::process::exit(22);
}

// SAFETY: every call is forwarded to `System` with the same layout and pointer; the counter
// only decides whether to end the process first.
unsafe impl GlobalAlloc for CappedAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        if live > CAP.load(Ordering::Relaxed) {
            out_of_memory();
        }
        // SAFETY: forwarded unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        if live > CAP.load(Ordering::Relaxed) {
            out_of_memory();
        }
        // SAFETY: forwarded unchanged.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // While moving, old and new blocks may both be live: count the new one in full first.
        let live = LIVE.fetch_add(new_size, Ordering::Relaxed) + new_size;
        if live > CAP.load(Ordering::Relaxed) {
            out_of_memory();
        }
        // SAFETY: forwarded unchanged.
        let moved = unsafe { System.realloc(ptr, layout, new_size) };
        if moved.is_null() {
            LIVE.fetch_sub(new_size, Ordering::Relaxed);
        } else {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        moved
    }
}
