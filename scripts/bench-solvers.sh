#!/usr/bin/env bash
# Time to solution, fluid.solver wcsph against dfsph, in alternation in the same minutes
# (docs/performance.md "Time to solution"): `droplet bench --scene drop` (the default 2 mm drop
# on a level plate) from t = 0 to UNTIL s, REPEATS pairs, each at PARTICLES particles on THREADS
# threads. Prints one JSON line a run into OUT and a Markdown table of the pairs.
#   PARTICLES=25000 UNTIL=0.02 REPEATS=3 THREADS=2 scripts/bench-solvers.sh
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=${DROPLET:-build/release/cli/droplet}
particles=${PARTICLES:-25000}
until_s=${UNTIL:-0.02}
repeats=${REPEATS:-3}
threads=${THREADS:-2}
out=${OUT:-bench-out/solvers-$particles.jsonl}
mkdir -p "$(dirname "$out")"
echo "{\"load_before\": \"$(cut -d' ' -f1-3 /proc/loadavg)\", \"date\": \"$(date -u +%FT%TZ)\"}" > "$out"
for r in $(seq "$repeats"); do
  for solver in wcsph dfsph; do
    OMP_WAIT_POLICY=PASSIVE "$droplet" bench --scene drop --particles "$particles" --threads "$threads" \
      --until "$until_s" --set fluid.solver=$solver --json >> "$out"
  done
done
echo "{\"load_after\": \"$(cut -d' ' -f1-3 /proc/loadavg)\"}" >> "$out"
python3 - "$out" <<'PY'
import json, sys
runs = [json.loads(l) for l in open(sys.argv[1]) if '"solver"' in l]
print(f"{json.loads(open(sys.argv[1]).readline())}")
print("| pair | solver | particles | steps | mean dt (s) | set by | iterations a step (density + divergence) | wall (s) | wcsph wall / dfsph wall |")
print("|---|---|---|---|---|---|---|---|---|")
for k in range(0, len(runs) - 1, 2):
    w, d = runs[k], runs[k + 1]
    for r in (w, d):
        limits = r["time_step_limit_steps"]
        most = max(limits, key=limits.get)
        its = f"{r['density_iterations_per_step']:.2f} + {r['divergence_iterations_per_step']:.2f}" if r["solver"] == "dfsph" else ""
        ratio = f"{w['wall_seconds'] / d['wall_seconds']:.2f}" if r is d else ""
        print(f"| {k // 2 + 1} | {r['solver']} | {r['particles']} | {r['steps']} | "
              f"{r['simulated_seconds'] / r['steps']:.3g} | {most} | {its} | {r['wall_seconds']:.1f} | {ratio} |")
PY
