//! No C runtime start files and no libc for the binary (it provides its own
//! `_start` and memory routines).
//! Passed here rather than in RUSTFLAGS so build scripts of dependencies keep
//! their normal start files.
fn main() {
    println!("cargo:rustc-link-arg-bins=-nostartfiles");
    // No libc either: a static executable whose only code is ours and sqd-core's.
    println!("cargo:rustc-link-arg-bins=-nostdlib");
    println!("cargo:rustc-link-arg-bins=-static");
}
