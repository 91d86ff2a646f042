//! The Cortex-M harness's firmware (scripts/cortex-m.sh): its own start-up (vector table, `.data`
//! and `.bss`, the FPU switched on), ARM semihosting for its arguments, its input and its output, and
//! SysTick around every step.
//!
//! Arguments (semihosting command line): `NAME SAMPLE_S STREAM.bin`. It reads the stream (rows of six
//! little-endian f64), replays it through controller NAME of the C ABI, and writes one line per
//! sample, the force's bits in hex, then `# steps N ticks T harness H calibration C stack S state B`:
//! the SysTick ticks spent inside the steps (each a call through a pointer of a function that calls
//! the controller's C entry point), the ticks of the same call of an empty function after each
//! (the harness's share, which the budget subtracts), the ticks of a loop of 20 000 instructions
//! (under QEMU's `-icount shift=0` a tick is a fixed number of instructions), the stack the steps
//! used (the painted stack's high-water mark) and the instance's bytes.
#![no_std]
#![no_main]

use core::arch::asm;
use core::ptr::{addr_of, addr_of_mut, read_volatile, write_volatile};

#[path = "../../common.rs"]
mod common;

const MAX_ROWS: usize = 5000;
static mut STREAM: [f64; 6 * MAX_ROWS] = [0.0; 6 * MAX_ROWS];
static mut OUT: [u8; 18 * MAX_ROWS + 256] = [0; 18 * MAX_ROWS + 256];
static mut MEM: common::Memory = common::Memory([0; 8192]);

extern "C" {
    static mut __sbss: u32;
    static mut __ebss: u32;
    static mut __sdata: u32;
    static mut __edata: u32;
    static __sidata: u32;
}

#[link_section = ".vector_table.exceptions"]
#[no_mangle]
#[used]
static EXCEPTIONS: [unsafe extern "C" fn() -> !; 14] = [fault; 14];

unsafe extern "C" fn fault() -> ! {
    exit(3)
}

/// Start-up: `.data` from flash, `.bss` zeroed, the FPU's coprocessors granted full access.
#[no_mangle]
pub unsafe extern "C" fn reset() -> ! {
    let (mut d, mut s) = (addr_of_mut!(__sdata), addr_of!(__sidata));
    while d < addr_of_mut!(__edata) {
        write_volatile(d, read_volatile(s));
        d = d.add(1);
        s = s.add(1);
    }
    let mut b = addr_of_mut!(__sbss);
    while b < addr_of_mut!(__ebss) {
        write_volatile(b, 0);
        b = b.add(1);
    }
    const CPACR: *mut u32 = 0xE000_ED88 as *mut u32;
    write_volatile(CPACR, read_volatile(CPACR) | (0xF << 20));
    asm!("dsb", "isb");
    let code = run();
    exit(code)
}

unsafe fn semihosting(op: u32, arg: *const u32) -> i32 {
    let r: i32;
    asm!("bkpt #0xab", inout("r0") op as i32 => r, in("r1") arg, options(nostack));
    r
}

unsafe fn exit(code: u32) -> ! {
    // SYS_EXIT with ADP_Stopped_ApplicationExit (0) or ADP_Stopped_RunTimeErrorUnknown (else)
    let reason = if code == 0 { 0x20026 } else { 0x20023 };
    semihosting(0x18, reason as *const u32);
    loop {
        asm!("wfi");
    }
}

unsafe fn write(bytes: &[u8]) {
    let tt = b":tt\0";
    let open = [tt.as_ptr() as u32, 4, 3];
    let h = semihosting(0x01, open.as_ptr());
    let args = [h as u32, bytes.as_ptr() as u32, bytes.len() as u32];
    semihosting(0x05, args.as_ptr());
}

const SYST_CSR: *mut u32 = 0xE000_E010 as *mut u32;
const SYST_RVR: *mut u32 = 0xE000_E014 as *mut u32;
const SYST_CVR: *mut u32 = 0xE000_E018 as *mut u32;

#[inline(always)]
fn ticks() -> u32 {
    unsafe { read_volatile(SYST_CVR) }
}

/// The ticks between two readings of the down-counting 24-bit SysTick.
#[inline(always)]
fn elapsed(a: u32, b: u32) -> u32 {
    a.wrapping_sub(b) & 0x00FF_FFFF
}

/// A loop of exactly 20 000 instructions (10 000 times `subs`, `bne`), timed.
#[inline(never)]
fn calibration() -> u32 {
    let a = ticks();
    unsafe {
        asm!("1:", "subs {0}, #1", "bne 1b", inout(reg) 10_000u32 => _, options(nomem, nostack));
    }
    elapsed(a, ticks())
}

/// The words below the stack pointer painted, to read the deepest the steps went.
const PAINT: u32 = 0x5AFE_57AC;
const PAINTED_BYTES: usize = 32 * 1024;

#[inline(never)]
unsafe fn paint() -> *mut u32 {
    let sp: *mut u32;
    asm!("mov {0}, sp", out(reg) sp);
    let low = sp.sub(PAINTED_BYTES / 4);
    let mut p = low;
    while p < sp.sub(64) {
        write_volatile(p, PAINT);
        p = p.add(1);
    }
    low
}

unsafe fn high_water(low: *mut u32, top: *mut u32) -> usize {
    let mut p = low;
    while p < top && read_volatile(p) == PAINT {
        p = p.add(1);
    }
    (top as usize) - (p as usize)
}

fn parse_f64(s: &[u8]) -> Option<f64> {
    // a decimal with an optional exponent, enough for a sample period (1e-4, 0.0001, 5e-05)
    let (mut mant, mut scale, mut exp, mut i, mut seen_dot, mut neg_exp) = (0f64, 0i32, 0i32, 0, false, false);
    while i < s.len() && (s[i].is_ascii_digit() || s[i] == b'.') {
        if s[i] == b'.' {
            seen_dot = true;
        } else {
            mant = mant * 10.0 + (s[i] - b'0') as f64;
            if seen_dot {
                scale -= 1;
            }
        }
        i += 1;
    }
    if i < s.len() && (s[i] == b'e' || s[i] == b'E') {
        i += 1;
        if i < s.len() && (s[i] == b'-' || s[i] == b'+') {
            neg_exp = s[i] == b'-';
            i += 1;
        }
        while i < s.len() && s[i].is_ascii_digit() {
            exp = exp * 10 + (s[i] - b'0') as i32;
            i += 1;
        }
    }
    if i != s.len() || s.is_empty() {
        return None;
    }
    let e = scale + if neg_exp { -exp } else { exp };
    let mut v = mant;
    for _ in 0..e.unsigned_abs() {
        if e < 0 {
            v /= 10.0;
        } else {
            v *= 10.0;
        }
    }
    Some(v)
}

unsafe fn run() -> u32 {
    // the command line: NAME SAMPLE_S STREAM.bin
    let mut cmd = [0u8; 512];
    let mut args = [cmd.as_mut_ptr() as u32, cmd.len() as u32];
    if semihosting(0x15, args.as_mut_ptr()) != 0 {
        write(b"error: no command line\n");
        return 2;
    }
    let cmd = &cmd[..args[1] as usize];
    let mut words = cmd.split(|&c| c == b' ').filter(|w| !w.is_empty());
    let (Some(name), Some(ts), Some(path)) = (words.next(), words.next(), words.next()) else {
        write(b"error: usage NAME SAMPLE_S STREAM.bin\n");
        return 2;
    };
    let Some(k) = common::NAMES.iter().position(|n| n.as_bytes() == name) else {
        write(b"error: unknown controller\n");
        return 2;
    };
    let Some(ts) = parse_f64(ts) else {
        write(b"error: bad sample period\n");
        return 2;
    };
    // the stream
    let mut name_z = [0u8; 256];
    name_z[..path.len()].copy_from_slice(path);
    let open = [name_z.as_ptr() as u32, 1, path.len() as u32];
    let h = semihosting(0x01, open.as_ptr());
    if h < 0 {
        write(b"error: cannot open the stream\n");
        return 2;
    }
    let flen = [h as u32];
    let bytes = semihosting(0x0C, flen.as_ptr()) as usize;
    let rows = bytes / 48;
    if rows == 0 || rows > MAX_ROWS || bytes % 48 != 0 {
        write(b"error: the stream must hold 1 to 5000 rows of six f64\n");
        return 2;
    }
    let stream = addr_of_mut!(STREAM) as *mut u8;
    let read = [h as u32, stream as u32, bytes as u32];
    if semihosting(0x06, read.as_ptr()) != 0 {
        write(b"error: short read\n");
        return 2;
    }
    let stream = &*(addr_of!(STREAM) as *const [f64; 6 * MAX_ROWS]);
    let mem = addr_of_mut!(MEM);
    if common::init(k, mem, ts) != 0 {
        write(b"error: init failed\n");
        return 1;
    }
    // SysTick: free running from its largest reload, on the processor clock
    write_volatile(SYST_RVR, 0x00FF_FFFF);
    write_volatile(SYST_CVR, 0);
    write_volatile(SYST_CSR, 0b101);
    let cal = calibration();
    // both called through a pointer, the controller's step and the harness's share of it
    let step = common::stepper(k);
    let empty = core::hint::black_box(common::empty as common::Step);
    let top: *mut u32;
    asm!("mov {0}, sp", out(reg) top);
    let low = paint();
    let out = &mut *addr_of_mut!(OUT);
    let mut at = 0;
    let (mut total, mut harness) = (0u64, 0u64);
    for n in 0..rows {
        let input = common::input(k, n as u32, &stream[6 * n..6 * n + 6]);
        let a = ticks();
        let bits = step(mem, &input);
        let b = ticks();
        total += elapsed(a, b) as u64;
        let a = ticks();
        core::hint::black_box(empty(mem, &input));
        let b = ticks();
        harness += elapsed(a, b) as u64;
        at += common::hex(bits, common::single(k), &mut out[at..]);
        out[at] = b'\n';
        at += 1;
    }
    let stack = high_water(low, top);
    at += summary(&mut out[at..], rows, total, harness, cal, stack, common::instance_size(k));
    write(&out[..at]);
    0
}

fn decimal(v: u64, out: &mut [u8]) -> usize {
    let mut digits = [0u8; 20];
    let (mut n, mut v) = (0, v);
    loop {
        digits[n] = b'0' + (v % 10) as u8;
        n += 1;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    for i in 0..n {
        out[i] = digits[n - 1 - i];
    }
    n
}

fn summary(out: &mut [u8], rows: usize, total: u64, harness: u64, cal: u32, stack: usize, state: usize) -> usize {
    let mut at = 0;
    for (label, v) in [
        (&b"# steps "[..], rows as u64),
        (b" ticks ", total),
        (b" harness ", harness),
        (b" calibration ", cal as u64),
        (b" stack ", stack as u64),
        (b" state ", state as u64),
    ] {
        out[at..at + label.len()].copy_from_slice(label);
        at += label.len();
        at += decimal(v, &mut out[at..]);
    }
    out[at] = b'\n';
    at + 1
}
