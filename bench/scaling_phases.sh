#!/usr/bin/env bash
# Issue 9: strong scaling with 1 and 2 ranks on this machine, and the per-phase costs (simulate,
# write, merge, density, load) that docs/SCALING.md's model is built from. Every configuration is
# run REPS times, interleaved, and the medians are printed.
#
#   bench/scaling_phases.sh BUILD_DIR [SCALE] [FRAMES] [REPS]
#
# SCALE multiplies the smoke preset's particles (16: about 10⁶ live at frame 24).
set -euo pipefail
build=$(cd "$1" && pwd)
scale=${2:-16}
frames=${3:-24}
reps=${4:-3}
w="$build/windfx"
work=$(mktemp -d /tmp/windfx-scaling.XXXXXX)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
run="run smoke --particle-scale $scale --frames 1-$frames --quiet --json"

seconds() { python3 -c 'import json,sys; j=json.load(sys.stdin); s=j["seconds"]; print(s["total"], s["writer_busy"], s["waited_for_writer"])'; }
wall() { local t0 t1; t0=$(date +%s.%N); "$@" > "$work/out.json"; t1=$(date +%s.%N); python3 -c "print($t1 - $t0)"; }

declare -A results
for r in $(seq 1 "$reps"); do
  rm -rf "$work"/c*
  results[whole2]+="$(wall "$w" $run --threads 2 --out "$work/c1/s.####.vdb") "
  results[whole1]+="$(wall "$w" $run --threads 1 --out "$work/c2/s.####.vdb") "
  # Two shards as two plain processes side by side, 1 thread each, then the merge.
  t0=$(date +%s.%N)
  "$w" $run --threads 1 --shard 0/2 --out "$work/c3/s.####.vdb" > "$work/s0.json" &
  "$w" $run --threads 1 --shard 1/2 --out "$work/c3/s.####.vdb" > "$work/s1.json"
  wait
  t1=$(date +%s.%N)
  results[shards2]+="$(python3 -c "print($t1 - $t0)") "
  results[merge]+="$(wall "$w" merge "$work/c3/s.####.vdb" --quiet --json) "
  results[mpi2]+="$(wall mpirun --oversubscribe -np 2 "$w" $run --threads 1 --out "$work/c4/s.####.vdb") "
  results[mpi2parts]+="$(wall mpirun --oversubscribe -np 2 "$w" $run --threads 1 --mpi-frames parts --out "$work/c5/s.####.vdb") "
  results[density]+="$(wall "$w" $run --threads 2 --density --out "$work/c6/s.####.vdb") "
done
last=$(printf '%04d' "$frames")
echo "points in frame $last: $("$w" inspect "$work/c1/s.$last.vdb" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["grids"][0]["points"])')"
echo "bytes: whole $(stat -c %s "$work/c1/s.$last.vdb"), parts $(stat -c %s "$work/c5/s.$last.part-0-of-2.vdb") + $(stat -c %s "$work/c5/s.$last.part-1-of-2.vdb")"
for k in whole2 whole1 shards2 merge mpi2 mpi2parts density; do
  python3 -c "import statistics,sys; v=[float(x) for x in sys.argv[2:]]; print(f'{sys.argv[1]:10s} median {statistics.median(v):7.3f} s  runs {v}')" "$k" ${results[$k]}
done
"$build/bench/frame_load_bench" 5 "$work/c1/s.$last.vdb" -- "$work/c5/s.$last.part-0-of-2.vdb" "$work/c5/s.$last.part-1-of-2.vdb"
