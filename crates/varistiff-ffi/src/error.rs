//! Status codes, the thread-local last-error message and the panic guard around every
//! exported function. Setting an error never allocates: the message is formatted into a
//! fixed thread-local buffer (truncated at `MSG_CAP - 1` bytes).

use core::cell::RefCell;
use core::fmt::Write;
use std::panic::{catch_unwind, AssertUnwindSafe};
use varistiff_core::VsaError;

/// Result of every `vst_*` function that can fail. 0 is success.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VstStatus {
    /// Success.
    VST_OK = 0,
    /// A required pointer argument was NULL (also: a handle set to NULL by its destroy).
    VST_ERR_NULL_POINTER = 1,
    /// The pointer does not point to a live handle of the expected type (wrong type,
    /// misaligned, or its magic was cleared).
    VST_ERR_INVALID_HANDLE = 2,
    /// A `struct_size` field or a buffer length does not match what the library expects.
    VST_ERR_WRONG_SIZE = 3,
    /// An input was NaN or infinite, or a result would be.
    VST_ERR_NON_FINITE = 4,
    /// A value outside its valid range.
    VST_ERR_OUT_OF_RANGE = 5,
    /// An invalid argument or combination (see the message).
    VST_ERR_INVALID_ARGUMENT = 6,
    /// An unknown built-in name.
    VST_ERR_UNKNOWN_NAME = 7,
    /// A requested torque or stiffness is infeasible for the joint.
    VST_ERR_INFEASIBLE = 8,
    /// An inner iteration did not converge.
    VST_ERR_NO_CONVERGENCE = 9,
    /// The plant state left its domain or the divergence bounds.
    VST_ERR_DIVERGED = 10,
    /// A Rust panic was caught (a bug in the library: please report it).
    VST_ERR_PANIC = 11,
}

/// Capacity of the last-error message buffer, including the terminating NUL: a buffer of
/// this size always receives the whole message.
pub const VST_ERROR_MESSAGE_CAPACITY: usize = 512;
const MSG_CAP: usize = VST_ERROR_MESSAGE_CAPACITY;

struct Msg {
    buf: [u8; MSG_CAP],
    len: usize,
}

impl Write for Msg {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        for &b in s.as_bytes() {
            if self.len + 1 >= MSG_CAP {
                break;
            }
            self.buf[self.len] = b;
            self.len += 1;
        }
        Ok(())
    }
}

thread_local! {
    // const-initialised and without Drop: plain TLS, no lazy allocation on first use.
    static LAST: RefCell<Msg> = const { RefCell::new(Msg { buf: [0; MSG_CAP], len: 0 }) };
}

/// A failure: its status and a message written into the thread-local buffer.
pub(crate) struct Fail(pub VstStatus);

pub(crate) fn set_message(args: core::fmt::Arguments<'_>) {
    LAST.with(|m| {
        if let Ok(mut m) = m.try_borrow_mut() {
            m.len = 0;
            let _ = m.write_fmt(args);
            let n = m.len;
            m.buf[n] = 0;
        }
    });
}

pub(crate) fn clear_message() {
    LAST.with(|m| {
        if let Ok(mut m) = m.try_borrow_mut() {
            m.len = 0;
            m.buf[0] = 0;
        }
    });
}

/// A failure with status `s` and a formatted message.
macro_rules! fail {
    ($s:expr, $($arg:tt)*) => {{
        $crate::error::set_message(format_args!($($arg)*));
        $crate::error::Fail($s)
    }};
}
pub(crate) use fail;

impl From<VsaError> for Fail {
    fn from(e: VsaError) -> Self {
        let s = match e {
            VsaError::NonFinite { .. } => VstStatus::VST_ERR_NON_FINITE,
            VsaError::OutOfRange { .. } | VsaError::NotPositive { .. } => {
                VstStatus::VST_ERR_OUT_OF_RANGE
            }
            VsaError::Invalid { .. } => VstStatus::VST_ERR_INVALID_ARGUMENT,
            VsaError::InfeasibleStiffness { .. } | VsaError::InfeasibleTorque { .. } => {
                VstStatus::VST_ERR_INFEASIBLE
            }
            VsaError::NoConvergence { .. } => VstStatus::VST_ERR_NO_CONVERGENCE,
            VsaError::Diverged { .. } => VstStatus::VST_ERR_DIVERGED,
        };
        set_message(format_args!("{e}"));
        Fail(s)
    }
}

impl Fail {
    /// The status of `e` with the message `msg` in its place (e.g. a stepper's failure
    /// with the state it stopped at), written into the buffer without allocating.
    pub(crate) fn with_message(e: VsaError, msg: impl core::fmt::Display) -> Self {
        let fail = Fail::from(e);
        set_message(format_args!("{msg}"));
        fail
    }
}

/// Runs `f`, catching panics; clears the message on success.
pub(crate) fn guard<F: FnOnce() -> Result<(), Fail>>(f: F) -> VstStatus {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => {
            clear_message();
            VstStatus::VST_OK
        }
        Ok(Err(Fail(s))) => s,
        Err(_) => {
            set_message(format_args!("internal error: a Rust panic was caught"));
            VstStatus::VST_ERR_PANIC
        }
    }
}

/// Copies the calling thread's last error message (empty after a success) into `buf`
/// (`len` bytes, NUL-terminated, truncated to fit). Returns the message length without the
/// NUL, so a return value >= `len` means it was truncated. `buf` may be NULL when `len` is
/// 0 (to query the length). Never allocates, never fails.
#[no_mangle]
pub unsafe extern "C" fn vst_last_error_message(buf: *mut core::ffi::c_char, len: usize) -> usize {
    catch_unwind(|| {
        LAST.with(|m| match m.try_borrow() {
            Ok(m) => {
                if !buf.is_null() && len > 0 {
                    let n = m.len.min(len - 1);
                    // SAFETY: the caller provides `len` writable bytes at `buf`.
                    unsafe {
                        core::ptr::copy_nonoverlapping(m.buf.as_ptr(), buf.cast::<u8>(), n);
                        *buf.add(n) = 0;
                    }
                }
                m.len
            }
            Err(_) => 0,
        })
    })
    .unwrap_or(0)
}

/// A static, NUL-terminated name of a status code (e.g. "VST_ERR_NON_FINITE"); "unknown"
/// for a value that is not a status.
#[no_mangle]
pub extern "C" fn vst_status_name(status: i32) -> *const core::ffi::c_char {
    let s: &'static [u8] = match status {
        0 => b"VST_OK\0",
        1 => b"VST_ERR_NULL_POINTER\0",
        2 => b"VST_ERR_INVALID_HANDLE\0",
        3 => b"VST_ERR_WRONG_SIZE\0",
        4 => b"VST_ERR_NON_FINITE\0",
        5 => b"VST_ERR_OUT_OF_RANGE\0",
        6 => b"VST_ERR_INVALID_ARGUMENT\0",
        7 => b"VST_ERR_UNKNOWN_NAME\0",
        8 => b"VST_ERR_INFEASIBLE\0",
        9 => b"VST_ERR_NO_CONVERGENCE\0",
        10 => b"VST_ERR_DIVERGED\0",
        11 => b"VST_ERR_PANIC\0",
        _ => b"unknown\0",
    };
    s.as_ptr().cast()
}
