//! Compiles the plugin layer (src/plugin.c, C11) against MuJoCo's headers with the warnings
//! as errors (-Wall -Wextra -Werror -pedantic), into a static archive linked whole into
//! the cdylib (its constructor registers the plugin). The headers: $MUJOCO_INCLUDE_DIR (the directory holding mujoco/mujoco.h),
//! else those of the `mujoco` wheel of $PYTHON (default python3): mujoco.HEADERS_DIR/..
//! The C compiler: $CC (default cc).

use std::env;
use std::path::PathBuf;
use std::process::Command;

fn mujoco_include() -> PathBuf {
    if let Ok(dir) = env::var("MUJOCO_INCLUDE_DIR") {
        return PathBuf::from(dir);
    }
    let python = env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let out = Command::new(&python)
        .args([
            "-c",
            "import mujoco, os; print(os.path.dirname(mujoco.HEADERS_DIR))",
        ])
        .output();
    match out {
        Ok(o) if o.status.success() => PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()),
        _ => panic!(
            "varistiff-mujoco needs MuJoCo's headers: set MUJOCO_INCLUDE_DIR to the directory \
             holding mujoco/mujoco.h, or PYTHON to an interpreter with the mujoco package \
             (tried {python})"
        ),
    }
}

fn run(cmd: &mut Command) {
    let status = cmd.status().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    assert!(status.success(), "{cmd:?} failed");
}

fn main() {
    let root = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap());
    let out = PathBuf::from(env::var("OUT_DIR").unwrap());
    let include = mujoco_include();
    assert!(
        include.join("mujoco").join("mujoco.h").is_file(),
        "no mujoco/mujoco.h under {}",
        include.display()
    );
    let cc = env::var("CC").unwrap_or_else(|_| "cc".into());
    let src = root.join("src").join("plugin.c");
    let obj = out.join("plugin.o");
    run(Command::new(&cc)
        .args([
            "-std=c11", "-O2", "-g", "-fPIC", "-Wall", "-Wextra", "-Werror", "-c",
        ])
        .arg("-I")
        .arg(root.join("../../include"))
        .arg("-I")
        .arg(&include)
        .arg(&src)
        .arg("-o")
        .arg(&obj));
    run(Command::new("ar")
        .arg("crs")
        .arg(out.join("libvsp_plugin.a"))
        .arg(&obj));
    println!("cargo:rustc-link-search=native={}", out.display());
    println!("cargo:rustc-link-lib=static:+whole-archive=vsp_plugin");
    println!("cargo:rustc-link-lib=dylib=dl");
    println!("cargo:rerun-if-changed=src/plugin.c");
    println!("cargo:rerun-if-changed=../../include/varistiff.h");
    println!("cargo:rerun-if-env-changed=MUJOCO_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=PYTHON");
    println!("cargo:rerun-if-env-changed=CC");
}
