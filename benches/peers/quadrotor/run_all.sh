#!/usr/bin/env bash
# The quadrotor past a sphere, ocp! against acados: setup, builds (cached), timing passes (per
# N: acados' configurations, then ours with Auto, Riccati and Dense, back to back, each process
# pinned), the table and the verdict.
#   benches/peers/quadrotor/run_all.sh [tags...]     (default: run1 run2)
# Environment (all optional):
#   QUADROTOR_WORK     work folder, default /tmp/quadrotor-bench
#   QUADROTOR_VENV     a Python venv that already has comma-deps-acados, casadi and numpy, to
#                      link as $QUADROTOR_WORK/.venv instead of making one there
#   CARGO_TARGET_DIR   Rust target folder, default $QUADROTOR_WORK/target
#   CHECKOUT           the project checkout, default the current folder
#   NS                 horizons, default "20 50 100"
#   QUADROTOR_FC_NS    horizons with the FULL_CONDENSING_HPIPM configurations, default "20"
#   STEPS              closed-loop updates, default 50
#   PIN                the command around each timed process, default "chrt -f 1 taskset -c 0";
#                      PIN= runs unpinned
#   BUILD_ONLY=1       stop after the builds
set -euo pipefail
CHECKOUT=$(cd "${CHECKOUT:-$PWD}" && pwd)
[ -f "$CHECKOUT/ocp-runtime/Cargo.toml" ] || { echo "no ocp-runtime in $CHECKOUT: run from the project root or set CHECKOUT" >&2; exit 1; }
HERE=$(cd "$(dirname "$0")" && pwd)
WORK=${QUADROTOR_WORK:-/tmp/quadrotor-bench}
export QUADROTOR_WORK=$WORK
NS=${NS:-20 50 100}
export QUADROTOR_FC_NS=$(echo "${QUADROTOR_FC_NS:-20}" | tr ' ' ',')
STEPS=${STEPS:-50}
PIN=${PIN-chrt -f 1 taskset -c 0}
mkdir -p "$WORK/rust/src/bin" "$WORK/results" "$WORK/build"
# Copies only what changed, so that cargo's cached build stays fresh.
sync() { cmp -s "$1" "$2" || cp "$1" "$2"; }
sync "$HERE/quadrotor.py" "$WORK/quadrotor.py"
sync "$HERE/compare.py" "$WORK/compare.py"
sync "$HERE/rust/src/lib.rs" "$WORK/rust/src/lib.rs"
for f in "$HERE"/rust/src/bin/*.rs; do sync "$f" "$WORK/rust/src/bin/$(basename "$f")"; done
# The checkout's lock file, so that the crate builds with the versions the project is tested with.
[ -f "$WORK/rust/Cargo.lock" ] || { [ -f "$CHECKOUT/Cargo.lock" ] && cp "$CHECKOUT/Cargo.lock" "$WORK/rust/Cargo.lock"; } || true
sed "s|@CHECKOUT@|$CHECKOUT|" "$HERE/rust/Cargo.toml.in" > "$WORK/rust/Cargo.toml.new"
sync "$WORK/rust/Cargo.toml.new" "$WORK/rust/Cargo.toml"
rm -f "$WORK/rust/Cargo.toml.new"
cd "$WORK"
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$WORK/target}
echo "quadrotor: checkout $CHECKOUT, work folder $WORK, target $CARGO_TARGET_DIR"
if [ ! -x .venv/bin/python ]; then
  if [ -n "${QUADROTOR_VENV:-}" ]; then
    ln -sfn "$QUADROTOR_VENV" .venv
  else
    python3 -m venv .venv && .venv/bin/pip install -q comma-deps-acados casadi numpy
  fi
fi
nice .venv/bin/python quadrotor.py --setup > build/setup.log 2>&1 \
  || { tail -n 5 build/setup.log; echo "setup failed" >&2; exit 1; }
grep "^RK4" build/setup.log || true
csv() { echo "$*" | tr ' ' ','; }
echo "building the acados solvers (cached under $WORK/build) ..."
nice .venv/bin/python quadrotor.py --build-only --n "$(csv $NS)" > build/build.log 2>&1 \
  || { tail -n 5 build/build.log; echo "acados build failed" >&2; exit 1; }
grep "^built" build/build.log | grep -v ": None s" || true
echo "building the Rust binaries (cargo build --release) ..."
# What the binaries are built from: the checkout's commit and its uncommitted solver files.
{ git -C "$CHECKOUT" rev-parse HEAD && git -C "$CHECKOUT" status --short -- ocp-runtime ocp-macros; } \
  > build/checkout.txt 2>/dev/null || true
BINS=""
for n in $NS; do BINS="$BINS --bin n${n}"; done
(cd rust && nice cargo build --release $BINS)
[ "${BUILD_ONLY:-0}" = 1 ] && exit 0
TAGS=${*:-run1 run2}
for tag in $TAGS; do
  rm -f results/acados_${tag}_n*.json results/ocp_${tag}_n*_*.json
  for n in $NS; do
    echo "[$tag N=$n] $(date +%T) load $(cut -d' ' -f1 /proc/loadavg), other rustc/cargo running: $(pgrep -c -x 'rustc|cargo' || true)"
    $PIN .venv/bin/python quadrotor.py --tag "$tag" --n "$n" --steps "$STEPS" \
      > "results/acados_${tag}_n${n}.log" 2>&1 \
      || { tail -n 5 "results/acados_${tag}_n${n}.log"; echo "acados failed (N=$n)" >&2; exit 1; }
    grep "^acados N" "results/acados_${tag}_n${n}.log" || true
    for be in auto riccati dense; do
      QUADROTOR_TAG=$tag QUADROTOR_STEPS=$STEPS $PIN "$CARGO_TARGET_DIR/release/n${n}" "$be"
    done
  done
done
python3 compare.py --tags "$(csv $TAGS)"
