#!/bin/sh
# A profile-guided build of beltsim-rapier: target/pgo/release/beltsim-rapier.
#
#   sh validation/bench/pgo-build.sh
#
# The same source and the same floating-point operations as `cargo build --release` (the same
# bits: checked by comparing crossings.csv), with the code laid out and inlined by a profile of
# the bench and a short run of each engine. It installs rustup's llvm-tools (for llvm-profdata)
# and takes about three release builds' time. validation/bench/reference.md gives what it
# gains. Not the default build: a profile is tied to the compiler and goes stale as the code
# changes, so it is made afresh here each time.
set -eu
cd "$(dirname "$0")/../.."
rustup component add llvm-tools >/dev/null 2>&1
sysroot=$(rustc --print sysroot)
host=$(rustc -vV | sed -n 's/^host: //p')
profdata="$sysroot/lib/rustlib/$host/bin/llvm-profdata"
root=$(pwd)
data="$root/target/pgo-profiles"
rm -rf "$data"
mkdir -p "$data"
BELTSIM_BUILD=pgo RUSTFLAGS="-Cprofile-generate=$data" cargo build --release --target-dir target/pgo-gen
gen=target/pgo-gen/release/beltsim-rapier
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
# The training: both engines on the bench's 2000-disk pack, the threaded step (on 500 disks a
# thread), and a short discharge of each engine through the whole protocol.
"$gen" bench --engine all --disks 2000 --steps 2000 --threads 1 >/dev/null
"$gen" bench --engine reference --disks 2000 --steps 20000 --threads 1 >/dev/null
BELTSIM_MIN_DISKS_PER_THREAD=500 "$gen" bench --engine reference --disks 2000 --steps 5000 --threads 2 >/dev/null
small="--set disks.count=400 --set run.max_crossings=150 --set measure.transient_crossings=30 --set measure.min_pile=100"
"$gen" run --engine reference $small --out "$scratch/reference" >/dev/null
"$gen" run --engine rapier $small --out "$scratch/rapier" >/dev/null
"$profdata" merge -o target/pgo.profdata "$data"
BELTSIM_BUILD=pgo RUSTFLAGS="-Cprofile-use=$root/target/pgo.profdata -Cllvm-args=-no-pgo-warn-mismatch" cargo build --release --target-dir target/pgo
echo "built target/pgo/release/beltsim-rapier"
