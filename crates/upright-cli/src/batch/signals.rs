//! Ctrl-C (SIGINT) and SIGTERM.
//!
//! The signal handler only writes the signal's number to a pipe; a thread reads
//! it and decides, outside signal context:
//!
//! - while a command that can stop cleanly is running ([`Graceful`]), the first
//!   signal is recorded ([`received`]) and raises [`stop_flag`], which stops the
//!   library's runs within 1024 steps (`upright::RunHooks::cancel`); the command
//!   then stops (a batch between cases, after or inside the cases in flight),
//!   writes what it documents (a valid truncated output, or for `simulate`
//!   nothing) and exits with 128 + the signal (130 for Ctrl-C, 143 for SIGTERM);
//! - otherwise, and for a second signal always, the run stops at once: its
//!   temporary files are removed, no target is touched (crate::output::atomic::abort), and
//!   the exit status is 128 + the signal.
//!
//! SIGKILL cannot be caught: its temporary files (`.NAME.upright-tmp-PID-…`) stay
//! until the next run writing the same target removes them (crate::output::atomic).

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::{Mutex, Once};

static WRITE_FD: AtomicI32 = AtomicI32::new(-1);
static RECEIVED: AtomicI32 = AtomicI32::new(0);
static GRACEFUL: AtomicBool = AtomicBool::new(false);
static STOP: AtomicBool = AtomicBool::new(false);
/// What the first signal does in graceful mode, as told to the user.
static STOPPING: Mutex<&str> = Mutex::new("");

extern "C" fn on_signal(signal: libc::c_int) {
    let byte = signal as u8;
    // SAFETY: write(2) is async-signal-safe; the buffer is one live byte.
    unsafe {
        libc::write(
            WRITE_FD.load(Ordering::Relaxed),
            (&byte as *const u8).cast(),
            1,
        );
    }
}

/// Installs the handlers for SIGINT and SIGTERM (once per process).
pub fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let mut fds = [0 as libc::c_int; 2];
        // SAFETY: `fds` has room for the two descriptors pipe2 writes.
        if unsafe { libc::pipe2(fds.as_mut_ptr(), libc::O_CLOEXEC) } != 0 {
            return; // no pipe: keep the default behaviour (terminate at once)
        }
        WRITE_FD.store(fds[1], Ordering::SeqCst);
        let read_fd = fds[0];
        std::thread::spawn(move || loop {
            let mut byte = 0u8;
            // SAFETY: reads one byte into a live buffer from our own pipe.
            let n = unsafe { libc::read(read_fd, (&mut byte as *mut u8).cast(), 1) };
            if n != 1 {
                continue;
            }
            let signal = i32::from(byte);
            let first = RECEIVED
                .compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst)
                .is_ok();
            if !(first && GRACEFUL.load(Ordering::SeqCst)) {
                errln!(
                    "interrupted: stopped at once; temporary files removed, outputs not replaced"
                );
                crate::output::atomic::abort(128 + signal);
            }
            STOP.store(true, Ordering::SeqCst);
            let stopping = *STOPPING.lock().unwrap_or_else(|e| e.into_inner());
            errln!("interrupted: {stopping} (press Ctrl-C again to stop at once)");
        });
        for signal in [libc::SIGINT, libc::SIGTERM] {
            // SAFETY: a zeroed sigaction with a valid handler and flags is valid.
            unsafe {
                let mut action: libc::sigaction = std::mem::zeroed();
                action.sa_sigaction = on_signal as *const () as libc::sighandler_t;
                action.sa_flags = libc::SA_RESTART;
                libc::sigemptyset(&mut action.sa_mask);
                libc::sigaction(signal, &action, std::ptr::null_mut());
            }
        }
    });
}

/// The first signal received, if any (`libc::SIGINT` or `libc::SIGTERM`).
pub fn received() -> Option<i32> {
    match RECEIVED.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// Raised by the first signal in graceful mode: the cancellation flag of the
/// library's runs (`upright::RunHooks::cancel`).
pub fn stop_flag() -> &'static AtomicBool {
    &STOP
}

/// While alive, the first signal only asks the command to stop (and raises
/// [`stop_flag`]); `stopping` says how, e.g. "finishing the cases in flight".
pub struct Graceful(());

impl Graceful {
    /// Enters graceful mode.
    pub fn enter(stopping: &'static str) -> Graceful {
        install();
        *STOPPING.lock().unwrap_or_else(|e| e.into_inner()) = stopping;
        GRACEFUL.store(true, Ordering::SeqCst);
        Graceful(())
    }
}

/// After a signal stopped a command that writes nothing when stopped: removes its
/// temporary files, says `what`, and exits with 128 + the signal.
pub fn exit_stopped(signal: i32, what: &str) -> ! {
    errln!("interrupted: {what}");
    crate::output::atomic::abort(128 + signal)
}

impl Drop for Graceful {
    fn drop(&mut self) {
        GRACEFUL.store(false, Ordering::SeqCst);
    }
}
