//! The core's typed specs as the C ABI takes them: NUL-terminated TOML text, parsed into
//! the spec types the Python API and the files use, with one-line errors naming the line
//! or the key. One place, so that the element, joint-controller and robot-controller
//! entry points report alike.

use core::ffi::{c_char, CStr};

use serde::de::DeserializeOwned;

use crate::error::{fail, Fail, VstStatus};
use crate::handle::deref;

fn one_line(e: toml::de::Error) -> String {
    e.message().trim().replace('\n', " ")
}

/// The UTF-8 text at `ptr` (NUL-terminated), the argument `name`.
///
/// # Safety
/// `ptr` is NULL or points to a NUL-terminated string.
pub(crate) unsafe fn text<'a>(ptr: *const c_char, name: &str) -> Result<&'a str, Fail> {
    let p = unsafe { deref(ptr, name)? };
    // SAFETY: non-NULL, NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| fail!(VstStatus::VST_ERR_INVALID_ARGUMENT, "{name} is not UTF-8"))
}

/// `text` as a TOML table; a syntax error names its line.
pub(crate) fn table(text: &str, what: &str) -> Result<toml::Table, Fail> {
    toml::from_str(text).map_err(|e| {
        let l = e.span().map_or(0, |s| {
            text[..s.start.min(text.len())].matches('\n').count() + 1
        });
        fail!(
            VstStatus::VST_ERR_INVALID_ARGUMENT,
            "{what}, line {l}: {}",
            one_line(e)
        )
    })
}

/// `table` as the spec `T`; an unknown or mistyped key is named.
pub(crate) fn typed<T: DeserializeOwned>(table: toml::Table, what: &str) -> Result<T, Fail> {
    table.try_into::<T>().map_err(|e| {
        fail!(
            VstStatus::VST_ERR_INVALID_ARGUMENT,
            "{what}: {}",
            one_line(e)
        )
    })
}
