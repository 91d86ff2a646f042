#!/usr/bin/env bash
# The compensators on the drive's processor, emulated (docs/embedded.md, "On an emulated Cortex-M"):
#
#   bash scripts/cortex-m.sh replay --controller NAME --stream IN.csv --out OUT.csv [--host] [--m7]
#   bash scripts/cortex-m.sh budget [--m7]
#   bash scripts/cortex-m.sh profile --controller NAME [--by part|function|line] [--m7]
#
# replay: IN.csv (header t_s,x_m,v_m_per_s,x_ref_m,v_ref_m_per_s,a_ref_m_per_s2; at most 5000 rows)
# through controller NAME of the C ABI (pid, pid-f32, dob, dob-f32, feedforward, feedforward-f32,
# adaptive, adaptive-f32, model-based; and adaptive-f32-double, the f32 law behind the double
# interface), built with its defaults at the stream's sample period, in a bare-metal firmware on QEMU's mps2-an386 (a Cortex-M4F; --m7: mps2-an500, a Cortex-M7 with the
# double-precision FPU), or on this machine with the same maths (--host). OUT.csv: u_n,u_bits (the
# force and its IEEE-754 bits in hex, 16 digits for a double, 8 for a float).
# budget: one line per controller, NAME INSTRUCTIONS_PER_STEP STACK_BYTES FLASH_BYTES STATE_BYTES, on
# a 2000-sample closed-loop stream (the paper's plant, the triangle, a 10 nm encoder): the
# instructions of a call of the controller's C entry point `fl_X_step`, averaged over the stream,
# the harness's share (the same call of an empty function, timed the same way) subtracted.
# profile: where NAME's step spends its instructions on the same stream's first 200 samples (the
# firmware built with line tables, QEMU's execution log, scripts/cortex_m_profile.py; --by part: the
# adaptive law's parts). Needs binutils-arm-none-eabi besides. A profile, not a measurement: its
# total is the budget's plus the harness's call.
# Needs cargo with the thumbv7em-none-eabihf target, qemu-system-arm (Debian: apt-get install
# qemu-system-arm) and rustup's llvm-tools (the budget's flash figures).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
FW="$ROOT/firmware"
TARGET=thumbv7em-none-eabihf
PY="$ROOT/.venv/bin/python"
[ -x "$PY" ] || PY=python3

die() { echo "cortex-m.sh: error: $*" >&2; exit 2; }

build_bare() { # $1: m4 | m7, $2: a suffix for the target directory (another build) -> the ELF's path
    local dir flags=(-C "link-arg=-T$FW/link.x")
    if [ "$1" = m7 ]; then
        dir="$FW/target/m7${2:-}"
        flags+=(-C target-cpu=cortex-m7 -C target-feature=+fp64)
    else
        dir="$FW/target/m4${2:-}"
    fi
    (cd "$FW" && CARGO_TARGET_DIR="$dir" CARGO_TARGET_THUMBV7EM_NONE_EABIHF_RUSTFLAGS="${flags[*]}" \
        cargo build -p frictionlab-firmware --release --target "$TARGET" --locked --quiet 2>/dev/null) \
        || (cd "$FW" && CARGO_TARGET_DIR="$dir" CARGO_TARGET_THUMBV7EM_NONE_EABIHF_RUSTFLAGS="${flags[*]}" \
            cargo build -p frictionlab-firmware --release --target "$TARGET" --locked)
    echo "$dir/$TARGET/release/frictionlab-firmware"
}

build_host() {
    (cd "$FW" && CARGO_TARGET_DIR="$FW/target/host" cargo build -p frictionlab-firmware-host --release --locked --quiet)
    echo "$FW/target/host/release/frictionlab-firmware-host"
}

# csv_to_bin IN.csv OUT.bin -> prints the sample period
csv_to_bin() {
    "$PY" - "$1" "$2" <<'EOF'
import csv, struct, sys
want = ["t_s", "x_m", "v_m_per_s", "x_ref_m", "v_ref_m_per_s", "a_ref_m_per_s2"]
with open(sys.argv[1], newline="") as fh:
    r = csv.reader(fh)
    head = [h.strip() for h in next(r)]
    if head != want:
        sys.exit(f"cortex-m.sh: error: {sys.argv[1]}: the header must be {','.join(want)}, got {','.join(head)}")
    rows = []
    for i, row in enumerate(r, 2):
        try:
            rows.append([float(v) for v in row])
        except ValueError:
            sys.exit(f"cortex-m.sh: error: {sys.argv[1]}, line {i}: not six numbers")
        if len(rows[-1]) != 6:
            sys.exit(f"cortex-m.sh: error: {sys.argv[1]}, line {i}: {len(rows[-1])} values, expected 6")
if not 2 <= len(rows) <= 5000:
    sys.exit(f"cortex-m.sh: error: {sys.argv[1]}: {len(rows)} rows; the harness takes 2 to 5000")
with open(sys.argv[2], "wb") as out:
    for row in rows:
        out.write(struct.pack("<6d", *row))
print(repr(rows[1][0] - rows[0][0]))
EOF
}

# run_bare ELF MACHINE CPU NAME SAMPLE STREAM.bin (the stream in the current directory)
run_bare() {
    timeout 600 qemu-system-arm -machine "$2" -cpu "$3" -nographic -monitor none -serial none -icount shift=0 \
        -semihosting-config "enable=on,target=native,arg=$4,arg=$5,arg=$6" -kernel "$1"
}

need_qemu() {
    command -v qemu-system-arm >/dev/null 2>&1 || die "qemu-system-arm is not installed (Debian: apt-get install qemu-system-arm)"
}

replay() {
    local name="" stream="" out="" host=0 m7=0
    while [ $# -gt 0 ]; do
        case "$1" in
            --controller) name="$2"; shift 2 ;;
            --stream) stream="$2"; shift 2 ;;
            --out) out="$2"; shift 2 ;;
            --host) host=1; shift ;;
            --m7) m7=1; shift ;;
            *) die "replay: unknown option $1" ;;
        esac
    done
    [ -n "$name" ] && [ -n "$stream" ] && [ -n "$out" ] || die "replay needs --controller NAME --stream IN.csv --out OUT.csv"
    [ -f "$stream" ] || die "no such stream: $stream"
    local work; work="$(mktemp -d)"
    trap 'rm -rf "$work"' RETURN
    local ts; ts="$(csv_to_bin "$stream" "$work/stream.bin")" || exit 2
    local raw="$work/raw.txt"
    if [ "$host" = 1 ]; then
        local exe; exe="$(build_host)"
        (cd "$work" && "$exe" "$name" "$ts" stream.bin) > "$raw" || exit $?
    else
        need_qemu
        local elf machine=mps2-an386 cpu=cortex-m4
        if [ "$m7" = 1 ]; then elf="$(build_bare m7)"; machine=mps2-an500; cpu=cortex-m7; else elf="$(build_bare m4)"; fi
        (cd "$work" && run_bare "$elf" "$machine" "$cpu" "$name" "$ts" stream.bin) > "$raw"
        if grep -q "^error" "$raw"; then cat "$raw" >&2; exit 2; fi
    fi
    "$PY" - "$raw" "$out" <<'EOF'
import struct, sys
lines = [l.strip() for l in open(sys.argv[1]) if l.strip()]
with open(sys.argv[2], "w") as out:
    out.write("u_n,u_bits\n")
    for l in lines:
        if l.startswith("#"):
            print(l[2:], file=sys.stderr)
            continue
        bits = int(l, 16)
        u = struct.unpack("<f", struct.pack("<I", bits))[0] if len(l) == 8 else struct.unpack("<d", struct.pack("<Q", bits))[0]
        out.write(f"{u!r},{l}\n")
EOF
}

# budget_stream OUT.bin ROWS: the budget's closed-loop stream (the paper's plant under the adaptive
# compensator, the triangle, a 10 nm encoder), its first ROWS samples
budget_stream() {
    "$PY" - "$1" "$2" <<'EOF'
import sys
import numpy as np
import frictionlab as fl
r = fl.track(fl.Plant.paper(), fl.AdaptiveGMS.paper(), fl.Triangle(), t_end_s=0.2,
             sensing=fl.Sensing(encoder_resolution_m=1e-8, velocity="difference"))
s = np.column_stack([r.time, r.x_measured, r.v_measured, r.x_ref, r.v_ref, r.a_ref])[:int(sys.argv[2])]
s.astype("<f8").tofile(sys.argv[1])
EOF
}

profile() {
    local name="" by=part m7=0
    while [ $# -gt 0 ]; do
        case "$1" in
            --controller) name="$2"; shift 2 ;;
            --by) by="$2"; shift 2 ;;
            --m7) m7=1; shift ;;
            *) die "profile: unknown option $1" ;;
        esac
    done
    [ -n "$name" ] || die "profile needs --controller NAME"
    need_qemu
    for t in addr2line nm objdump; do
        command -v "arm-none-eabi-$t" >/dev/null 2>&1 \
            || die "profile needs arm-none-eabi-$t (Debian: apt-get install binutils-arm-none-eabi)"
    done
    local work; work="$(mktemp -d)"
    trap 'rm -rf "$work"' RETURN
    budget_stream "$work/stream.bin" 201
    local elf machine=mps2-an386 cpu=cortex-m4 flavour=m4
    if [ "$m7" = 1 ]; then machine=mps2-an500; cpu=cortex-m7; flavour=m7; fi
    elf="$(CARGO_PROFILE_RELEASE_DEBUG=line-tables-only build_bare "$flavour" -profile)"
    (cd "$work" && timeout 600 qemu-system-arm -machine "$machine" -cpu "$cpu" -nographic -monitor none \
        -serial none -icount shift=0 -semihosting-config "enable=on,target=native,arg=$name,arg=1e-4,arg=stream.bin" \
        -d in_asm,exec,nochain -D exec.log -kernel "$elf" > out.txt)
    if grep -q "^error" "$work/out.txt"; then cat "$work/out.txt" >&2; exit 2; fi
    "$PY" "$ROOT/scripts/cortex_m_profile.py" "$elf" "$work/exec.log" --controller "$name" --by "$by"
}

budget() {
    local m7=0
    [ "${1:-}" = "--m7" ] && m7=1
    need_qemu
    local work; work="$(mktemp -d)"
    trap 'rm -rf "$work"' RETURN
    budget_stream "$work/stream.bin" 2001
    local elf machine=mps2-an386 cpu=cortex-m4
    if [ "$m7" = 1 ]; then elf="$(build_bare m7)"; machine=mps2-an500; cpu=cortex-m7; else elf="$(build_bare m4)"; fi
    local names="pid pid-f32 dob dob-f32 feedforward feedforward-f32 adaptive adaptive-f32 model-based adaptive-model adaptive-model-f32"
    for n in $names; do
        (cd "$work" && run_bare "$elf" "$machine" "$cpu" "$n" 1e-4 stream.bin | grep "^#" | sed "s/^/$n /") >> "$work/summary.txt"
    done
    # flash per controller: the code reachable from its step in the C ABI's static library for the
    # same processor (each function its own section there; the firmware inlines them into its loop)
    local cpuflag="" libdir="$ROOT/target/cortex-m4"
    if [ "$m7" = 1 ]; then cpuflag="-C target-cpu=cortex-m7 -C target-feature=+fp64"; libdir="$ROOT/target/cortex-m7"; fi
    (cd "$ROOT" && CARGO_TARGET_DIR="$libdir" CARGO_TARGET_THUMBV7EM_NONE_EABIHF_RUSTFLAGS="$cpuflag" \
        cargo build -p frictionlab-ffi --release --target "$TARGET" --locked --quiet 2>/dev/null)
    local lib="$libdir/$TARGET/release/libfrictionlab_ffi.a"
    local llvm; llvm="$(rustc --print sysroot)/lib/rustlib/x86_64-unknown-linux-gnu/bin"
    "$PY" - "$work/summary.txt" "$lib" "$llvm" "$ROOT/scripts" <<'EOF'
import subprocess, sys
summary, lib, llvm = sys.argv[1:4]
sys.path.insert(0, sys.argv[4])
from arm_callgraph import call_graph, reachable, sizes as sizes_of
steps = {"pid": "fl_pid_step", "pid-f32": "fl_pid_sp_step", "dob": "fl_dob_step", "dob-f32": "fl_dob_sp_step",
         "feedforward": "fl_feedforward_step", "feedforward-f32": "fl_feedforward_sp_step",
         "adaptive": "fl_adaptive_gms_step", "adaptive-f32": "fl_adaptive_gms_sp_step",
         "model-based": "fl_model_based_step", "adaptive-model": "fl_adaptive_model_step",
         "adaptive-model-f32": "fl_adaptive_model_sp_step"}
try:
    graph, sizes = call_graph(lib, f"{llvm}/llvm-objdump"), sizes_of(lib, f"{llvm}/llvm-nm")
except (OSError, subprocess.CalledProcessError):
    graph, sizes = {}, {}
def reach(root):
    return reachable(graph, root)
# the Rust core library's panic and formatting code (reached by every controller's bounds checks,
# never run) and the compiler's helpers are shared: counted once, apart
def shared(f):
    return (f.startswith("_ZN4core") or (f.startswith("_R") and ("_4core" in f[:60] or "17compiler_builtins" in f))
            or "compiler_builtins" in f or f.startswith("__"))
def flash(root):
    return sum(sizes.get(f, 0) for f in reach(root) if not shared(f))
print("NAME INSTRUCTIONS_PER_STEP STACK_BYTES FLASH_BYTES STATE_BYTES")
for line in open(summary):
    w = line.split()
    name, vals = w[0], dict(zip(w[2::2], map(int, w[3::2])))
    per_tick = 20000 / vals["calibration"]
    instructions = (vals["ticks"] - vals["harness"]) * per_tick / vals["steps"]
    print(f"{name} {instructions:.0f} {vals['stack']} {flash(steps[name]) if sizes else 'n/a'} {vals['state']}")
if sizes:
    common = set().union(*(reach(s) for s in steps.values()))
    print(f"# shared by all: {sum(sizes.get(f, 0) for f in common if shared(f))} bytes (the core library's panic and "
          f"formatting code, the compiler's helpers)")
EOF
}

case "${1:-}" in
    replay) shift; replay "$@" ;;
    budget) shift; budget "$@" ;;
    profile) shift; profile "$@" ;;
    *) die "usage: cortex-m.sh replay --controller NAME --stream IN.csv --out OUT.csv [--host] [--m7] | budget [--m7]" \
           "| profile --controller NAME [--by part|function|line] [--m7]" ;;
esac
