#!/usr/bin/env bash
# How reproducible the static angle of a calibrated c is (docs/validation.md, "Calibration",
# "The spread of the angle at a fixed c"). The coarse level drop of the CI check
# (CliCalibrate.CalibrateThenCacheThenRunReachesTheAngle, tests/data/calibrate-level.yaml: 1 mm,
# dx 0.25 mm, 257 particles) is calibrated to TARGET degrees in a fresh cache, then run RUNS
# times for T_END s with its start height (1.125e-3 m in that file) moved by k * 1e-11 m
# (k = 0 .. RUNS-1): a change in the last bits of the state, as a new order of a sum makes.
# Prints each run's mean cap-fit angle over the second half of the run, and the mean and sample
# standard deviation over the runs.
# Usage: scripts/validate-calibration-spread.sh     env: OUT, TARGET (90), RUNS (12), T_END (1.2)
# Two runs at a time, one thread each. Needs build/release/cli/droplet and python3.
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=$(realpath "${DROPLET:-build/release/cli/droplet}")
out=${OUT:-/tmp/droplet-validate/calibration-spread}
target=${TARGET:-90}
runs=${RUNS:-12}
t_end=${T_END:-1.2}
mkdir -p "$out"
# The CI check's scene, with the run length set to T_END.
sed "s/^time: { end: [^,]*,/time: { end: $t_end,/" tests/data/calibrate-level.yaml > "$out/level.yaml"
export XDG_CACHE_HOME="$out/cache"
OMP_WAIT_POLICY=PASSIVE "$droplet" calibrate --contact-angle "$target" "$out/level.yaml" | grep -E "^(trial|result)"
one() {
  local z
  z=$(python3 -c "print(repr(1.125e-3 + $1 * 1e-11))")
  OMP_WAIT_POLICY=PASSIVE "$droplet" run "$out/level.yaml" -q -o "$out/run-$1" \
    --set "surfaces.0.contact_angle_deg=$target" --set "drops.0.position=[0, 0, $z]" > /dev/null
}
export -f one; export droplet out target
seq 0 $((runs - 1)) | xargs -P 2 -I{} bash -c 'one {}'
python3 - "$out" "$runs" <<'PY'
import csv, math, statistics, sys
out, runs = sys.argv[1], int(sys.argv[2])
means = []
for k in range(runs):
    rows = list(csv.DictReader(open(f"{out}/run-{k}/series.csv")))
    end = float(rows[-1]["time"])
    a = [float(r["contact_angle_deg"]) for r in rows
         if float(r["time"]) >= 0.5 * end and math.isfinite(float(r["contact_angle_deg"]))]
    mean = sum(a) / len(a) if a else float("nan")
    print(f"run {k}: start height +{k}e-11 m: {mean:.1f} deg over {len(a)} frames, "
          f"{rows[-1]['particles']} particles at the end")
    means.append(mean)
print(f"mean {statistics.mean(means):.1f} deg, sd {statistics.stdev(means):.1f} deg over {runs} runs")
PY
