#!/usr/bin/env bash
# Instruction counts (callgrind's Ir, total instructions executed) of two whole `mavguide`
# processes, release build: (a) one `run` of examples/single-building.toml, (b) the 64-run
# perimeter batch over a generated thesis-env1 city (seed 1) on one thread. Instruction counts
# are repeatable where wall time on a shared machine is not; they include process start-up and
# map loading. Needs valgrind (`apt-get install -y valgrind`).
#
#   scripts/callgrind.sh            # build, measure, print both totals
#   KEEP=dir scripts/callgrind.sh   # also keep the callgrind.out files in dir (for callgrind_annotate)
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
command -v valgrind >/dev/null || { echo "valgrind not found: apt-get install -y valgrind" >&2; exit 1; }

cargo build --release --locked -q -p mavguide-cli
bin="${CARGO_TARGET_DIR:-$root/target}/release/mavguide"

out="${KEEP:-$(mktemp -d)}"
mkdir -p "$out"
"$bin" gen city --preset thesis-env1 --seed 1 -o "$out/thesis-env1.geojson" >/dev/null 2>&1

# Runs the command under callgrind, writing its profile to $out/callgrind.$1.out; prints its Ir.
measure() {
    local name="$1"
    shift
    valgrind --tool=callgrind --callgrind-out-file="$out/callgrind.$name.out" "$@" \
        >/dev/null 2>"$out/valgrind.$name.log"
    awk '/^(summary|totals):/ { print $2; exit }' "$out/callgrind.$name.out"
}

# 1234567 -> 1,234,567
commas() { sed ':a;s/\B[0-9]\{3\}\>/,&/;ta' <<<"$1"; }

run_ir=$(measure run "$bin" run examples/single-building.toml)
batch_ir=$(measure batch "$bin" batch --map "$out/thesis-env1.geojson" --threads 1)

printf '%-62s %18s\n' "process (release build, $(valgrind --version))" "instructions (Ir)"
printf '%-62s %18s\n' "mavguide run examples/single-building.toml" "$(commas "$run_ir")"
printf '%-62s %18s\n' "mavguide batch --map <thesis-env1 seed 1> --threads 1" "$(commas "$batch_ir")"
[ -n "${KEEP:-}" ] || rm -rf "$out"
