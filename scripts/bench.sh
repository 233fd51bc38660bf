#!/usr/bin/env bash
# Makes the figures of docs/performance.md: builds droplet and the benchmarks, then runs
# `droplet bench` (scaling, threads, dam break, plate triangles) and the Google Benchmarks.
# Everything goes to bench-out/ (JSON lines and text), each file headed by the machine and its
# load. Usage: scripts/bench.sh [quick]   (quick: small sizes only, a minute or two)
# Takes about 8 minutes on 2 cores otherwise (1M particles included). Timings are only as quiet as the machine:
# check `uptime` first, and compare runs made at the same load.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build build/release -j2 --target droplet bench_engine bench_contact >/dev/null

out=bench-out
mkdir -p "$out"
bin=build/release/cli/droplet
quick=${1:-}

header() {
  echo "# $(date -u +%FT%TZ) $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
  echo "# load before: $(cut -d' ' -f1-3 /proc/loadavg)"
}

# Three repeats of each run: take the fastest (the least disturbed by other work).
repeat3() { for _ in 1 2 3; do "$@"; done; }

if [ "$quick" = quick ]; then
  sizes=(10000 50000); big_steps=10
else
  sizes=(10000 50000 200000 1000000); big_steps=10
fi

{
  header
  for n in "${sizes[@]}"; do
    steps=50; [ "$n" -ge 200000 ] && steps=$big_steps
    [ "$n" -ge 1000000 ] && steps=5
    repeat3 "$bin" bench --scene slope --particles "$n" --threads 2 --steps "$steps" --warmup 2 --json
  done
  echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$out/slope-scaling.jsonl"

{
  header
  n=${sizes[-1]}; [ "$n" -gt 200000 ] && n=200000
  repeat3 "$bin" bench --scene slope --particles "$n" --threads 1 2 --steps "$big_steps" --warmup 2 --json
  repeat3 "$bin" bench --scene dambreak --particles "$n" --threads 1 2 --steps "$big_steps" --warmup 2 --json
  echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$out/threads.jsonl"

# The Verlet lists against lists rebuilt every step (fluid.neighbour_skin), alternated.
{
  header
  n=${sizes[-1]}; [ "$n" -gt 200000 ] && n=200000
  for _ in 1 2; do
    for skin in 0 0.1; do
      "$bin" bench --scene slope --particles "$n" --threads 1 2 --steps "$big_steps" --warmup 3 \
        --set fluid.neighbour_skin="$skin" --json
    done
  done
  echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$out/neighbour-skin.jsonl"

{
  header
  for cells in 8 22 71 224 500; do
    repeat3 "$bin" bench --scene slope --particles 50000 --threads 2 --steps 20 --warmup 2 \
      --plate-cells "$cells" --json
  done
  echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
} | tee "$out/plate-triangles.jsonl"

OMP_NUM_THREADS=2 build/release/bench/bench_engine --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_min_time=0.2 | tee "$out/bench_engine.txt"
build/release/bench/bench_contact --benchmark_min_time=0.1 | tee "$out/bench_contact.txt"
