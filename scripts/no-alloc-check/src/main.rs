//! Links sqd-core into a binary with no `std`, no `alloc` and no global
//! allocator, and runs its offline planning on a small grid: if sqd-core
//! needed an allocator, this would not link.
//!
//! `_start` is entered directly by the kernel (no C runtime: the binary is
//! linked with `-nostartfiles`); it realigns the stack, calls [`run`] and exits
//! with its code through the `exit_group` system call. Exit code 0: the DDP
//! converged and the pattern stops at `eps`.
#![no_std]
#![no_main]

use sqd_core::commands::StepPlan;
use sqd_core::ddp::{optimize_pattern, DdpSettings, DdpStatus, DdpWorkspace};
use sqd_core::local_optimization::local_optimization;
use sqd_core::sqd::Sqd;

/// Grid intervals of the problem: two 0.2 m steps on a 1 cm grid.
const N: usize = 40;

fn run() -> i32 {
    let plan = StepPlan {
        n_steps: 2,
        step_length: 0.2,
        v_max: 0.3,
        dx: 0.01,
        eps: 0.005,
    };
    let (mut x, mut p_cmd, mut v_cmd) = ([0.0; N + 1], [0.0; N + 1], [0.0; N + 1]);
    if plan.commands(&mut x, &mut p_cmd, &mut v_cmd).is_err() {
        return 2;
    }
    let Ok(sqd) = Sqd::new(plan.dx, 0.8, 1.0, plan.eps, 9.81) else {
        return 3;
    };
    let (mut v, mut p) = ([0.0; N + 1], [0.0; N]);
    if local_optimization(&sqd, &p_cmd, &v_cmd, &mut v, &mut p).is_err() {
        return 4;
    }
    let mut buffer = [0.0; DdpWorkspace::required_len(N)];
    let Ok(mut ws) = DdpWorkspace::new(&mut buffer, N) else {
        return 5;
    };
    match optimize_pattern(&sqd, &p_cmd, &v_cmd, None, &DdpSettings::default(), &mut ws) {
        Ok(r) if r.status == DdpStatus::Converged && ws.v()[N] - plan.eps < 1e-12 => 0,
        Ok(_) => 6,
        Err(_) => 7,
    }
}

// The C runtime is absent, so the few memory routines that code generation may
// call are defined here. Volatile accesses keep the compiler from turning the
// loops back into calls to themselves.

/// `memset(3)`.
#[no_mangle]
pub unsafe extern "C" fn memset(s: *mut u8, c: i32, n: usize) -> *mut u8 {
    for i in 0..n {
        // SAFETY: the caller guarantees `s..s+n` is writable.
        unsafe { core::ptr::write_volatile(s.add(i), c as u8) };
    }
    s
}

/// `memcpy(3)`.
#[no_mangle]
pub unsafe extern "C" fn memcpy(dst: *mut u8, src: *const u8, n: usize) -> *mut u8 {
    for i in 0..n {
        // SAFETY: the caller guarantees both ranges are valid and disjoint.
        unsafe { core::ptr::write_volatile(dst.add(i), core::ptr::read_volatile(src.add(i))) };
    }
    dst
}

/// `memmove(3)`.
#[no_mangle]
pub unsafe extern "C" fn memmove(dst: *mut u8, src: *const u8, n: usize) -> *mut u8 {
    if (dst as usize) < (src as usize) {
        // SAFETY: forward copy is correct when dst precedes src.
        unsafe { memcpy(dst, src, n) }
    } else {
        for i in (0..n).rev() {
            // SAFETY: the caller guarantees both ranges are valid.
            unsafe { core::ptr::write_volatile(dst.add(i), core::ptr::read_volatile(src.add(i))) };
        }
        dst
    }
}

/// `memcmp(3)`.
#[no_mangle]
pub unsafe extern "C" fn memcmp(a: *const u8, b: *const u8, n: usize) -> i32 {
    for i in 0..n {
        // SAFETY: the caller guarantees both ranges are readable.
        let (x, y) = unsafe {
            (
                core::ptr::read_volatile(a.add(i)),
                core::ptr::read_volatile(b.add(i)),
            )
        };
        if x != y {
            return i32::from(x) - i32::from(y);
        }
    }
    0
}

/// `bcmp(3)`.
#[no_mangle]
pub unsafe extern "C" fn bcmp(a: *const u8, b: *const u8, n: usize) -> i32 {
    // SAFETY: same contract as memcmp.
    unsafe { memcmp(a, b, n) }
}

/// Referenced by the precompiled `core`; never called with `panic = "abort"`.
#[no_mangle]
pub extern "C" fn rust_eh_personality() {}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    exit(101)
}

fn exit(code: i32) -> ! {
    // SAFETY: exit_group(code) takes one integer argument and never returns.
    unsafe {
        core::arch::asm!("syscall", in("rax") 231, in("rdi") code, options(noreturn, nostack));
    }
}

extern "C" fn entry() -> ! {
    exit(run())
}

// The kernel enters with rsp 16-byte aligned; a `call` then gives `entry` the
// alignment the C ABI expects.
core::arch::global_asm!(
    ".globl _start",
    "_start:",
    "xor rbp, rbp",
    "and rsp, -16",
    "call {entry}",
    "ud2",
    entry = sym entry,
);
