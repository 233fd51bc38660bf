#!/usr/bin/env bash
# Issue 16's cost target: the share of a run's wall time the vapour solve takes (docs/performance.md,
# "The vapour solve on nested grids"). Runs scenes/evaporating_sessile.yaml (1 uL, S = 1000) on one
# thread to t = END (default 0.2 s of flow) RUNS times (default 3) and prints, per run, the user CPU
# time (/usr/bin/time), the wall time, the vapour stage's wall seconds and its share of the wall
# time (the stage profile droplet run prints), the solves and layouts; then the median share and
# the range. One thread, so a loaded machine stretches every stage alike: the share compares
# between loads, the seconds do not. The flow is chaotic (the film a drop spreads into, and so
# the grid, differ with any change of the fluxes), so run i shifts the drop by i - 1 um along x
# (a hundredth of the spacing): the runs sample that spread instead of repeating one path.
#   scripts/bench-vapour-share.sh [RUNS] [END] [--set key=value ...]
# FIRST=k starts at run k (the shift k - 1 um), to add runs to an earlier set.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
end=${2:-0.2}
shift $(($# > 2 ? 2 : $#))
droplet=${DROPLET:-build/release/cli/droplet}
scene=scenes/evaporating_sessile.yaml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '| run | load | user CPU (s) | wall (s) | vapour (wall s) | vapour share | solves | layouts | last CG iterations |\n'
printf '|---|---|---|---|---|---|---|---|---|\n'
first=${FIRST:-1}
for ((i = first; i < first + runs; ++i)); do
  load=$(cut -d' ' -f1 /proc/loadavg)
  shift_x=$(python3 -c "print(($i - 1) * 1e-6)")
  /usr/bin/time -f 'user %U' -o "$work/time" "$droplet" run "$scene" --threads 1 \
    --set time.end="$end" --set "drops.0.position=[$shift_x,0,0.67e-3]" "$@" \
    -o "$work/run$i" >"$work/log" 2>&1
  python3 - "$work/log" "$work/time" "$i" "$load" >>"$work/rows" <<'EOF'
import re, sys
log = open(sys.argv[1]).read()
user = float(re.search(r"user ([0-9.]+)", open(sys.argv[2]).read()).group(1))
wall = float(re.search(r"in ([0-9.]+) s wall", log).group(1))
vapour = float(re.search(r"vapour ([0-9.e+-]+)", log.split("stage seconds:")[1]).group(1))
m = re.search(r"vapour field: (\d+) solves .*?, (\d+) grid layouts; the last: (\d+) air cells, (\d+) CG", log)
share = vapour / wall
print("%s %s %.2f %.2f %.2f %.4f %s %s %s" % (sys.argv[3], sys.argv[4], user, wall, vapour, share,
      m.group(1), m.group(2), m.group(4)))
EOF
  tail -1 "$work/rows" | awk '{printf "| %s | %s | %s | %s | %s | %.1f %% | %s | %s | %s |\n", $1, $2, $3, $4, $5, 100 * $6, $7, $8, $9}'
done
sort -k6 -g "$work/rows" | awk 'NR == 1 {lo = hi = $3} {s[NR] = $6; lo = $3 < lo ? $3 : lo; hi = $3 > hi ? $3 : hi}
  END {printf "\nvapour share: median %.1f %%, range %.1f-%.1f %% over %d runs; user CPU %.2f-%.2f s\n",
    100 * s[int((NR + 1) / 2)], 100 * s[1], 100 * s[NR], NR, lo, hi}'
