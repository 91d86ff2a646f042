//! The Cortex-M harness's host side (scripts/cortex-m.sh `--host`): the firmware's replay over the C
//! ABI built for this machine with the bare-metal build's maths (the core's `libm` feature), so the
//! two give the same bits. `frictionlab-firmware-host NAME SAMPLE_S STREAM.bin` prints what the
//! firmware prints (without the cycle and stack figures, which are the target's).
use std::io::Write;

#[path = "../../common.rs"]
mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        eprintln!("usage: frictionlab-firmware-host NAME SAMPLE_S STREAM.bin");
        std::process::exit(2);
    }
    let Some(k) = common::NAMES.iter().position(|n| *n == args[1]) else {
        eprintln!("error: unknown controller {:?}; expected one of {}", args[1], common::NAMES.join(", "));
        std::process::exit(2);
    };
    let ts: f64 = args[2].parse().unwrap_or_else(|_| {
        eprintln!("error: bad sample period {:?}", args[2]);
        std::process::exit(2)
    });
    let bytes = std::fs::read(&args[3]).unwrap_or_else(|e| {
        eprintln!("error: cannot read {}: {e}", args[3]);
        std::process::exit(2)
    });
    if bytes.is_empty() || bytes.len() % 48 != 0 || bytes.len() / 48 > 5000 {
        eprintln!("error: the stream must hold 1 to 5000 rows of six f64");
        std::process::exit(2);
    }
    let stream: Vec<f64> = bytes.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
    let mut mem = Box::new(common::Memory([0; 8192]));
    let mem: *mut common::Memory = &mut *mem;
    if unsafe { common::init(k, mem, ts) } != 0 {
        eprintln!("error: init failed");
        std::process::exit(1);
    }
    let mut out = String::with_capacity(stream.len() * 3);
    let mut buf = [0u8; 16];
    for (n, row) in stream.chunks_exact(6).enumerate() {
        let input = common::input(k, n as u32, row);
        let bits = unsafe { common::stepper(k)(mem, &input) };
        let d = common::hex(bits, common::single(k), &mut buf);
        out.push_str(std::str::from_utf8(&buf[..d]).unwrap());
        out.push('\n');
    }
    std::io::stdout().write_all(out.as_bytes()).unwrap();
}
