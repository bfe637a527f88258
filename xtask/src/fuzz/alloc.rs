//! A global allocator that watches the largest single allocation made by
//! the fuzzed call on the current thread.
//!
//! The fuzz driver arms it around each call ([`watch`]): every allocation
//! request on that thread updates a per-thread maximum, which the driver
//! compares with the target's bound (a finding when above). A request above
//! [`HARD_CAP`] while armed is never served: the allocator writes the input
//! being run to the crash file the driver named ([`CrashPath`]) and aborts, so an
//! input that asks for, say, 2^40 points cannot take the machine's memory.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::CString;

/// Requests above this many bytes while armed abort the process (1 GiB).
pub const HARD_CAP: usize = 1 << 30;

/// The allocator: [`System`] plus the per-thread bookkeeping.
pub struct Tracking;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static LARGEST: Cell<usize> = const { Cell::new(0) };
    static INPUT: Cell<(*const u8, usize)> = const { Cell::new((std::ptr::null(), 0)) };
    static CRASH_PATH: Cell<*const libc::c_char> = const { Cell::new(std::ptr::null()) };
}

fn note(size: usize) {
    let armed = ARMED.try_with(Cell::get).unwrap_or(false);
    if !armed {
        return;
    }
    let _ = LARGEST.try_with(|l| l.set(l.get().max(size)));
    if size > HARD_CAP {
        over_cap(size);
    }
}

#[cold]
fn over_cap(size: usize) -> ! {
    // No allocation from here on: raw writes only.
    let (ptr, len) = INPUT.try_with(Cell::get).unwrap_or((std::ptr::null(), 0));
    let path = CRASH_PATH.try_with(Cell::get).unwrap_or(std::ptr::null());
    let mut msg = *b"\nfuzz: unbounded allocation (a request above the 1 GiB cap); the input is in the crash file\n";
    // the requested size, in decimal, without allocating
    let mut digits = [0u8; 24];
    let mut at = digits.len();
    digits[at - 1] = b'\n';
    at -= 1;
    let mut v = size;
    loop {
        at -= 1;
        digits[at] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    let label = b"fuzz: bytes requested: ";
    // SAFETY: plain libc calls on buffers that outlive them; the input and
    // path pointers were set by `watch` from live borrows for its duration.
    unsafe {
        if !path.is_null() && !ptr.is_null() {
            let fd = libc::open(path, libc::O_CREAT | libc::O_WRONLY | libc::O_TRUNC, 0o644);
            if fd >= 0 {
                libc::write(fd, ptr.cast(), len);
                libc::close(fd);
            }
        }
        libc::write(2, msg.as_mut_ptr().cast(), msg.len());
        libc::write(2, label.as_ptr().cast(), label.len());
        libc::write(2, digits[at..].as_ptr().cast(), digits.len() - at);
        libc::abort();
    }
}

// SAFETY: every method forwards to `System` unchanged; the bookkeeping
// touches only const-initialised thread-locals without destructors.
unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        System.alloc_zeroed(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        System.realloc(ptr, layout, new_size)
    }
}

/// Where an over-cap abort writes the input (the driver sets one per target).
pub struct CrashPath(CString);

impl CrashPath {
    /// A crash-file path (a path with a NUL byte is replaced by a fixed name).
    pub fn new(path: &std::path::Path) -> Self {
        let s = path.to_string_lossy().into_owned();
        Self(CString::new(s).unwrap_or_else(|_| CString::from(c"fuzz-over-cap")))
    }
}

/// Run `f` with the watch armed on this thread; returns its result and the
/// largest single allocation request it made, bytes.
pub fn watch<R>(input: &[u8], crash: &CrashPath, f: impl FnOnce() -> R) -> (R, usize) {
    INPUT.with(|c| c.set((input.as_ptr(), input.len())));
    CRASH_PATH.with(|c| c.set(crash.0.as_ptr()));
    LARGEST.with(|l| l.set(0));
    ARMED.with(|a| a.set(true));
    struct Disarm;
    impl Drop for Disarm {
        fn drop(&mut self) {
            ARMED.with(|a| a.set(false));
            INPUT.with(|c| c.set((std::ptr::null(), 0)));
            CRASH_PATH.with(|c| c.set(std::ptr::null()));
        }
    }
    let guard = Disarm;
    let r = f();
    drop(guard);
    (r, LARGEST.with(Cell::get))
}
