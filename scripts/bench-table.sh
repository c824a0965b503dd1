#!/usr/bin/env bash
# Issue 7's comparison in one command: builds the Release benchmarks and prints their tables —
# the bare field rate, W1 (smoke, RK2) against OpenVDB's points::advectPoints on the same wind,
# W2 (dust, second order) against Blender's figure, and writeFrame against OpenVDB's own
# point-grid write (bench/workloads_bench.cpp and bench/write_floor_bench.cpp say what each
# row is). The figures belong to the machine: docs/PERFORMANCE.md records them with lscpu.
#
#   scripts/bench-table.sh [PARTICLES] [REPETITIONS]      defaults: 1000000 3
set -euo pipefail
particles=${1:-1000000}
repetitions=${2:-3}
cd "$(dirname "$0")/.."
cmake --preset default >/dev/null
cmake --build --preset default --target workloads_bench write_floor_bench >/dev/null
echo "== $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) CPU(s), $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "== field, W1, OpenVDB advectPoints, W2 (1 and 2 threads)"
./build/bench/workloads_bench "$particles" 24 "$repetitions" 1,2 main | sed -n '/^medians/,$p'
echo
echo "== cache writing against OpenVDB's own point-grid write"
./build/bench/write_floor_bench "$((repetitions * 2 + 1))"
