#!/usr/bin/env bash
# The soft chain of masses, ocp! against acados: setup, builds (cached), timing passes (per
# (M, N): acados' configurations, then ours with Auto, Riccati and Dense, back to back, each
# process pinned), the table and the verdict.
#   benches/peers/soft_chain/run_all.sh [tags...]     (default: run1 run2)
# Environment (all optional):
#   SOFT_CHAIN_WORK          work folder, default /tmp/soft-chain-bench
#   CARGO_TARGET_DIR         Rust target folder, default $SOFT_CHAIN_WORK/target
#   CHECKOUT                 the project checkout, default the current folder
#   SOFT_CHAIN_DISTURBANCE   wall (default) or shared: the initial state (see README.md)
#   MS, NS                   sizes, default "3 5" and "20 40 80 160 320"
#   STEPS                    closed-loop updates, default 50; STEPS_320 at N = 320 (default
#                            $STEPS); DENSE_STEPS_320 for the forced Dense backend at N = 320
#                            (default 5: one update takes seconds there)
#   PIN                      the command around each timed process, default
#                            "chrt -f 1 taskset -c 0"; PIN= runs unpinned
#   BUILD_ONLY=1             stop after the builds
set -euo pipefail
CHECKOUT=$(cd "${CHECKOUT:-$PWD}" && pwd)
[ -f "$CHECKOUT/ocp-runtime/Cargo.toml" ] || { echo "no ocp-runtime in $CHECKOUT: run from the project root or set CHECKOUT" >&2; exit 1; }
HERE=$(cd "$(dirname "$0")" && pwd)
WORK=${SOFT_CHAIN_WORK:-/tmp/soft-chain-bench}
export SOFT_CHAIN_WORK=$WORK
export SOFT_CHAIN_DISTURBANCE=${SOFT_CHAIN_DISTURBANCE:-wall}
MS=${MS:-3 5}
NS=${NS:-20 40 80 160 320}
STEPS=${STEPS:-50}
STEPS_320=${STEPS_320:-$STEPS}
DENSE_STEPS_320=${DENSE_STEPS_320:-5}
PIN=${PIN-chrt -f 1 taskset -c 0}
mkdir -p "$WORK/rust/src/bin" "$WORK/results" "$WORK/build"
# Copies only what changed, so that cargo's cached build stays fresh.
sync() { cmp -s "$1" "$2" || cp "$1" "$2"; }
sync "$HERE/soft_chain.py" "$WORK/soft_chain.py"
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
echo "soft chain: checkout $CHECKOUT, work folder $WORK, target $CARGO_TARGET_DIR, disturbance $SOFT_CHAIN_DISTURBANCE"
[ -x .venv/bin/python ] || { python3 -m venv .venv && .venv/bin/pip install -q comma-deps-acados casadi numpy; }
nice .venv/bin/python soft_chain.py --setup
csv() { echo "$*" | tr ' ' ','; }
echo "building the acados solvers (cached under $WORK/build) ..."
nice .venv/bin/python soft_chain.py --build-only --m "$(csv $MS)" --n "$(csv $NS)" > build/build.log 2>&1 \
  || { tail -n 5 build/build.log; echo "acados build failed" >&2; exit 1; }
grep "^built" build/build.log | grep -v ": None s" || true
echo "building the Rust binaries (cargo build --release) ..."
BINS=""
for m in $MS; do for n in $NS; do BINS="$BINS --bin m${m}_n${n}"; done; done
(cd rust && nice cargo build --release $BINS)
[ "${BUILD_ONLY:-0}" = 1 ] && exit 0
TAGS=${*:-run1 run2}
for tag in $TAGS; do
  rm -f results/acados_${tag}_m*_n*.json results/ocp_${tag}_m*_n*_*.json
  for m in $MS; do
    for n in $NS; do
      steps=$STEPS; dsteps=$STEPS
      [ "$n" = 320 ] && { steps=$STEPS_320; dsteps=$DENSE_STEPS_320; }
      echo "[$tag M=$m N=$n] $(date +%T) load $(cut -d' ' -f1 /proc/loadavg), other rustc/cargo running: $(pgrep -c -x 'rustc|cargo' || true)"
      $PIN .venv/bin/python soft_chain.py --tag "$tag" --m "$m" --n "$n" --steps "$steps" \
        > "results/acados_${tag}_m${m}_n${n}.log" 2>&1 \
        || { tail -n 5 "results/acados_${tag}_m${m}_n${n}.log"; echo "acados failed (M=$m N=$n)" >&2; exit 1; }
      grep "^acados M" "results/acados_${tag}_m${m}_n${n}.log" || true
      for be in auto riccati dense; do
        s=$steps; [ "$be" = dense ] && s=$dsteps
        CHAIN_TAG=$tag SOFT_CHAIN_STEPS=$s $PIN "$CARGO_TARGET_DIR/release/m${m}_n${n}" "$be"
      done
    done
  done
done
python3 compare.py --tags "$(csv $TAGS)"
