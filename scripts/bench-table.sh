#!/usr/bin/env bash
# The performance table in one command (issues 7 and 23): builds the Release benchmarks and the CLI
# and prints, measured in this one run, each figure beside its peer and its target:
#   - the bare field rate, W1 (smoke, RK2) against OpenVDB's points::advectPoints on the same wind,
#     W2 (dust, second order) against Blender's figure (bench/workloads_bench.cpp);
#   - the frame writer against OpenVDB's own conversion + write + fsync of the same points, and
#     against the disk's own write + fsync of the same bytes (bench/write_floor_bench.cpp);
#   - how long `windfx run smoke --particle-scale 16` waits for its writer (its --json summary);
#   - the peak resident memory of `windfx run` per live particle, measured from outside
#     (bench/memory_bench.cpp `command`), default and --low-memory;
#   - `windfx merge` of a two-shard frame against the run's own writer, per point.
# The figures belong to the machine: docs/PERFORMANCE.md records them with the CPU and the date.
#
#   scripts/bench-table.sh [PARTICLES] [REPETITIONS] [full]     defaults: 1000000 3
# `full` adds the rows that take minutes: W1's cost per step from 10⁵ to 10⁷ particles, the
# 4·10⁶-particle memory runs and the hidden-I/O run at --particle-scale 160.
set -euo pipefail
particles=${1:-1000000}
repetitions=${2:-3}
full=${3:-}
cd "$(dirname "$0")/.."
cmake --preset default >/dev/null
cmake --build --preset default --target windfx workloads_bench write_floor_bench memory_bench >/dev/null
windfx=./build/windfx
scratch=$(mktemp -d "${TMPDIR:-/tmp}/windfx-bench-table.XXXXXX")
trap 'rm -rf "$scratch"' EXIT

# A number from windfx's --json summary: json_number FILE KEY (the first "KEY": value).
json_number() { grep -o "\"$2\":[-0-9.e+]*" "$1" | head -1 | cut -d: -f2; }

echo "== $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) CPU(s), $(date -u '+%Y-%m-%d %H:%M UTC'), code $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
echo
echo "== field, W1 against OpenVDB advectPoints, W2 against Blender (1 and 2 threads)"
echo "   targets (issue 23): field ≥ 60 M evaluations/s per core; W1 ≥ 5× advectPoints; W2 ≥ 30× Blender"
./build/bench/workloads_bench "$particles" 24 "$repetitions" 1,2 main | sed -n '/^medians/,$p'
if [ "$full" = full ]; then
    # The per-particle-step cost across sizes: W1 at 10⁵, 10⁶ and 10⁷ particles, 2 threads.
    echo
    echo "== W1 per CPU-second from 10⁵ to 10⁷ particles (2 threads); target (issue 23): within 20 %"
    rates=""
    for n in 100000 1000000 10000000; do
        rate=$(./build/bench/workloads_bench "$n" 24 "$repetitions" 2 w1 | sed -n 's/^W1 (M steps per CPU-second) *\([0-9.]*\).*/\1/p')
        rates="$rates $rate"
    done
    echo "$rates" | awk '{ lo = $1; hi = $1; for (i = 2; i <= NF; ++i) { if ($i < lo) lo = $i; if ($i > hi) hi = $i }
        printf "| 10⁵ | 10⁶ | 10⁷ | largest / smallest | target |\n|---|---|---|---|---|\n"
        printf "| %s | %s | %s | **%.2f** | ≤ 1.20 |\n", $1, $2, $3, hi / lo }'
fi
echo
echo "== the frame writer against OpenVDB's own point-grid write and against the disk"
echo "   targets (issue 23, 2 threads): ≥ 2.5× OpenVDB's conversion + write + fsync; ≥ 0.75 of the disk"
./build/bench/write_floor_bench "$((repetitions * 2 + 1))" 2>/dev/null | sed -n '/^| points | threads | floor+fsync/,$p'
echo

# The run, its writer in the background: how long the simulation waited for it.
hidden_io() {
    local scale=$1 frames=$2 out="$scratch/run-$1"
    rm -rf "$out"
    "$windfx" run smoke --particle-scale "$scale" --frames "$frames" --out "$out/smoke.####.vdb" --json --quiet \
        >"$scratch/run.json"
    local total waited busy live
    total=$(grep -o '"seconds":{"total":[-0-9.e+]*' "$scratch/run.json" | cut -d: -f3)
    waited=$(json_number "$scratch/run.json" waited_for_writer)
    busy=$(json_number "$scratch/run.json" writer_busy)
    live=$(json_number "$scratch/run.json" live)
    awk -v s="$scale" -v f="$frames" -v t="$total" -v w="$waited" -v b="$busy" -v l="$live" 'BEGIN {
        printf "| `windfx run smoke --particle-scale %s --frames %s` | %d | %.2f | %.2f | %.2f | **%.1f %%** | ≤ 10 %% |\n",
            s, f, l, t, b, w, 100 * w / t }'
    rm -rf "$out"
}
echo "== hidden I/O: the simulation waiting for its writer (2 threads, default settings, every frame fsynced)"
echo "| command | live particles at the end | total s | writer busy s | waited s | waited / total | target |"
echo "|---|---|---|---|---|---|---|"
hidden_io 16 1-72
if [ "$full" = full ]; then hidden_io 160 1-72; fi
echo

echo "== memory: peak resident memory of windfx run itself, from outside (ru_maxrss), per live particle"
if [ "$full" = full ]; then
    ./build/bench/memory_bench command 160 30
    ./build/bench/memory_bench command 160 30 low-memory | tail -1
else
    ./build/bench/memory_bench command 16 72
    ./build/bench/memory_bench command 16 72 low-memory | tail -1
    echo "(targets ≤ 80 and ≤ 60 are for 4·10⁶ and 10⁷ particles: run with 'full')"
fi
echo

# Merge: frame 72 of a two-shard run against the unsharded run's writer, per point. The writer's
# time per point is the write_floor_bench figure above; here both are timed end to end per frame.
echo "== merge: windfx merge of a frame from two shards against writing the frame (per point)"
shards="$scratch/shards"
for r in 0 1; do
    "$windfx" run smoke --particle-scale 16 --frames 72 --shard "$r/2" --out "$shards/smoke.####.vdb" --quiet
done
start=$(date +%s.%N)
"$windfx" merge "$shards/smoke.####.vdb" --frames 72 --json --quiet >"$scratch/merge.json"
command_seconds=$(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { print e - s }')
merge_seconds=$(json_number "$scratch/merge.json" seconds)  # the frame's merge, without the process's start
merged_points=$(json_number "$scratch/merge.json" points)
write_ms=$(./build/bench/write_floor_bench loop windfx "$merged_points" 2 3 | sed -n 's/.*: \([0-9.]*\) ms per write/\1/p')
awk -v p="$merged_points" -v m="$merge_seconds" -v c="$command_seconds" -v w="$write_ms" 'BEGIN {
    printf "| points | merge s (whole command) | M points/s | writeFrame of as many points, ms | merge / write | target |\n|---|---|---|---|---|---|\n"
    printf "| %d | %.3f (%.3f) | %.2f | %.1f | **%.2f×** | ≤ 1.5× |\n", p, m, c, 1e-6 * p / m, w, m / (w / 1000) }'
