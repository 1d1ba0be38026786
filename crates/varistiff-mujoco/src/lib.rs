//! The MuJoCo actuator plugin `varistiff.vsa` (src/plugin.c, docs/mujoco.md): this crate
//! links the C ABI (varistiff-ffi) and the plugin layer into one shared library that
//! `mujoco.mj_loadPluginLibrary` loads; its constructor registers the plugin.

// The C ABI's functions are called from plugin.c: keep the crate linked in.
pub use varistiff::vst_abi_version;

extern "C" {
    fn vst_mujoco_plugin_version() -> i32;
}

/// The MuJoCo header version the plugin was compiled against (mjVERSION_HEADER, e.g.
/// 4002000 for 4.2.0).
#[no_mangle]
pub extern "C" fn vst_mujoco_built_for() -> i32 {
    // SAFETY: a plain C function without arguments or side effects.
    unsafe { vst_mujoco_plugin_version() }
}
