//! Opaque handles: a `#[repr(C)]` box whose first field is a per-type magic number,
//! checked before every use and cleared by destroy. Destroy takes the caller's pointer by
//! address and sets it to NULL, so a later call through that variable fails with
//! `VST_ERR_NULL_POINTER`; a call through another, stale copy of the pointer reads freed
//! memory and is undefined behaviour (see docs/embedding.md).

use crate::error::{fail, Fail, VstStatus};

/// A handle type: its magic and its name for messages.
pub(crate) trait Handle: Sized {
    const MAGIC: u64;
    const NAME: &'static str;
    fn clear_magic(&mut self);
}

/// Implements [`Handle`] for a `#[repr(C)]` struct with a leading `magic: u64`.
macro_rules! handle {
    ($t:ty, $magic:expr, $name:expr) => {
        impl $crate::handle::Handle for $t {
            const MAGIC: u64 = $magic;
            const NAME: &'static str = $name;
            fn clear_magic(&mut self) {
                self.magic = 0;
            }
        }
    };
}
pub(crate) use handle;

fn check<T: Handle>(p: *const T) -> Result<(), Fail> {
    if p.is_null() {
        return Err(fail!(
            VstStatus::VST_ERR_NULL_POINTER,
            "{} handle is NULL",
            T::NAME
        ));
    }
    // alignments are powers of two
    if (p as usize) & (core::mem::align_of::<T>() - 1) != 0 {
        return Err(fail!(
            VstStatus::VST_ERR_INVALID_HANDLE,
            "{} handle is misaligned",
            T::NAME
        ));
    }
    // SAFETY: non-null and aligned; the first 8 bytes of every handle are its magic (repr(C)).
    let magic = unsafe { core::ptr::read_volatile(p.cast::<u64>()) };
    if magic != T::MAGIC {
        return Err(fail!(
            VstStatus::VST_ERR_INVALID_HANDLE,
            "not a live {} handle (wrong type or destroyed)",
            T::NAME
        ));
    }
    Ok(())
}

/// The handle behind `p`, checked.
pub(crate) unsafe fn get<'a, T: Handle>(p: *const T) -> Result<&'a T, Fail> {
    check(p)?;
    // SAFETY: checked above; the caller owns the handle for the duration of the call.
    Ok(unsafe { &*p })
}

/// The handle behind `p`, checked, mutable (one thread per handle at a time).
pub(crate) unsafe fn get_mut<'a, T: Handle>(p: *mut T) -> Result<&'a mut T, Fail> {
    check(p)?;
    // SAFETY: as in `get`; the caller does not use the handle from another thread meanwhile.
    Ok(unsafe { &mut *p })
}

/// Boxes `value` and writes the pointer to `out`.
pub(crate) unsafe fn publish<T: Handle>(out: *mut *mut T, value: T) -> Result<(), Fail> {
    if out.is_null() {
        return Err(fail!(
            VstStatus::VST_ERR_NULL_POINTER,
            "output pointer is NULL"
        ));
    }
    let p = Box::into_raw(Box::new(value));
    // SAFETY: `out` is non-null and points to writable storage for a pointer.
    unsafe { *out = p };
    Ok(())
}

/// Checks that `out` is non-null (before any work), setting `*out` to NULL.
pub(crate) unsafe fn null_out<T>(out: *mut *mut T) -> Result<(), Fail> {
    if out.is_null() {
        return Err(fail!(
            VstStatus::VST_ERR_NULL_POINTER,
            "output pointer is NULL"
        ));
    }
    // SAFETY: non-null, writable.
    unsafe { *out = core::ptr::null_mut() };
    Ok(())
}

/// Destroys the handle `*pp` (NULL: nothing to do), clearing its magic first, and sets
/// `*pp` to NULL.
pub(crate) unsafe fn destroy<T: Handle>(pp: *mut *mut T) -> Result<(), Fail> {
    if pp.is_null() {
        return Err(fail!(
            VstStatus::VST_ERR_NULL_POINTER,
            "pointer to the {} handle is NULL",
            T::NAME
        ));
    }
    // SAFETY: non-null pointer to the caller's handle variable.
    let p = unsafe { *pp };
    if p.is_null() {
        return Ok(());
    }
    check(p)?;
    // SAFETY: a live handle created by `publish` (Box::into_raw).
    let mut b = unsafe { Box::from_raw(p) };
    b.clear_magic();
    drop(b);
    unsafe { *pp = core::ptr::null_mut() };
    Ok(())
}

/// `*p`, or `VST_ERR_NULL_POINTER` naming `what`.
pub(crate) unsafe fn deref<'a, T>(p: *const T, what: &str) -> Result<&'a T, Fail> {
    if p.is_null() {
        return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "{what} is NULL"));
    }
    // SAFETY: non-null; the caller passes a valid pointer to a T.
    Ok(unsafe { &*p })
}

/// `&mut *p`, or `VST_ERR_NULL_POINTER` naming `what`.
pub(crate) unsafe fn deref_mut<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Fail> {
    if p.is_null() {
        return Err(fail!(VstStatus::VST_ERR_NULL_POINTER, "{what} is NULL"));
    }
    // SAFETY: as in `deref`.
    Ok(unsafe { &mut *p })
}

/// Checks a caller-declared struct size against the library's.
pub(crate) fn check_size<T>(declared: usize, what: &str) -> Result<(), Fail> {
    let want = core::mem::size_of::<T>();
    if declared != want {
        return Err(fail!(
            VstStatus::VST_ERR_WRONG_SIZE,
            "{what}.struct_size = {declared}, expected {want} (header and library differ?)"
        ));
    }
    Ok(())
}

/// A finite value, or `VST_ERR_NON_FINITE` naming `what`.
#[inline]
pub(crate) fn finite(what: &str, v: f64) -> Result<f64, Fail> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(fail!(
            VstStatus::VST_ERR_NON_FINITE,
            "{what} = {v} is not finite"
        ))
    }
}

/// Every value of `values` finite, or `VST_ERR_NON_FINITE` naming the first that is not
/// (`names[i]` for `values[i]`): one pass over the values on the hot path (the MuJoCo
/// plugin's transmission, called per actuator and RK4 stage), the names only on failure.
#[inline]
pub(crate) fn all_finite<const N: usize>(names: [&str; N], values: [f64; N]) -> Result<(), Fail> {
    if values.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    for (n, v) in names.iter().zip(values) {
        finite(n, v)?;
    }
    Ok(())
}
