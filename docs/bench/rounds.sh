#!/usr/bin/env bash
# Runs `arbor bench` and the Rust peer benches (the floor, bonsai-bt, rhai) in interleaved
# rounds and writes all RESULT lines to one log, so ratios come from one run.
#
#   docs/bench/rounds.sh PEERS_DIR [LOG]
#
# PEERS_DIR is shared/bench/peers. Env: ROUNDS (3), BENCH_RUNS (5), BENCH_SECS (1.0),
# CARGO_TARGET_DIR for the peers' build (default: a folder in the system temp dir).
set -euo pipefail
peers="$(cd "$1" && pwd)"
repo="$(cd "$(dirname "$0")/../.." && pwd)"
out="${2:-run-$(date -u +%Y%m%dT%H%M%SZ).txt}"
export BENCH_RUNS="${BENCH_RUNS:-5}" BENCH_SECS="${BENCH_SECS:-1.0}"
rounds="${ROUNDS:-3}"
peer_target="${CARGO_TARGET_DIR:-$(dirname "$(mktemp -u)")/bt-peers-target}"
(cd "$peers/rust" && CARGO_TARGET_DIR="$peer_target" cargo build --release --locked -q)
(cd "$repo" && cargo build --release -q)
arbor="$repo/target/release/arbor"
echo "# $(date -u +%FT%TZ) $(uname -srm) nproc=$(nproc) rounds=$rounds runs=$BENCH_RUNS secs=$BENCH_SECS" > "$out"
for r in $(seq 1 "$rounds"); do
  echo "# round $r loadavg: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out"
  for bench in "$peer_target/release/floor_bench" "$peer_target/release/bonsai_bench" \
               "$peer_target/release/rhai_bench" "$arbor bench"; do
    $bench | sed -u "s/^RESULT /RESULT round=$r /" >> "$out"
  done
done
echo "log: $out"
