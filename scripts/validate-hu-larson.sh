#!/usr/bin/env bash
# Sessile caps that hold an angle of their own (model.tension_form: physical, Young's angle on
# the plate, no gravity) evaporating by diffusion (docs/model.md 5b) against Hu & Larson (2002):
# the lifetime against the rate -pi a D dc (0.27 theta^2 + 1.30) of the shape the drop has
# along its life (the cap of its volume at the cap fit's angle; and the footprint radius at the
# line angle), against Popov's exact total (2005) for every angle, and against the closed-form
# constant-angle lifetime at the mean cap fit angle; Popov's total in place of Hu & Larson's fit
# for theta_e > 90 deg. Runs DISABLED_CapLifeSweep of tests/test_diffusion_evaporation.cpp for
# the cases "volume,theta_e,R0/dx,S[,removal fraction];..." (m^3, deg, -, -, -; removal 0.5 when
# not given) of CAP_LIFE_CASES, JOBS at a time
# (default 1), and prints the table of docs/validation.md, "Lifetimes of caps against Hu &
# Larson". Default cases: 0.5, 1 and 5 uL at 30, 45, 60, 90 and 120 deg, R0/dx 5, S = 2e4. Then
# DISABLED_ConfinedSweep for CONFINED_CASES "radius,R/dx;..." (m, -): a quarter ball in the
# corner of a groove of meshes/grooved_plate.obj against a half ball on its flat part, at
# equal volume (table "Confinement"). PARTS="caps confined" (default) says which to run.
set -euo pipefail
cd "$(dirname "$0")/.."
test_binary=${TEST_BINARY:-build/release/tests/test_diffusion_evaporation}
default=""
for v in 0.5e-9 1e-9 5e-9; do
  for a in 30 45 60 90 120; do default+="$v,$a,5,2e4;"; done
done
cases=${CAP_LIFE_CASES:-${default%;}}
jobs=${JOBS:-1}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
i=0
IFS=';' read -ra list <<<"$cases"
parts=${PARTS:-caps confined}
[[ " $parts " == *" caps "* ]] || list=()
for c in "${list[@]}"; do
  printf '%03d %s\n' "$i" "$c"
  i=$((i + 1))
done | xargs -r -P "$jobs" -L 1 sh -c 'CAP_LIFE_CASES="$1" nice "'"$test_binary"'" \
  --gtest_also_run_disabled_tests --gtest_filter="DiffusionEvaporation.DISABLED_CapLifeSweep" \
  > "'"$out"'/$0.log" 2>&1 || echo "case $1 failed (see its log)" >&2'
if [[ " $parts " == *" confined "* ]]; then
  CONFINED_CASES=${CONFINED_CASES:-"0.1e-3,5;0.1e-3,10;0.1e-3,20;0.3e-3,5;0.3e-3,10"} nice "$test_binary" \
    --gtest_also_run_disabled_tests --gtest_filter="DiffusionEvaporation.DISABLED_ConfinedSweep" \
    >"$out/confined.txt" 2>&1 || echo "the confined sweep failed (see its log)" >&2
fi
cat "$out"/[0-9]*.log 2>/dev/null | python3 -c '
import math, re, sys
print("| volume (uL) | theta_e (deg) | R0/dx as run | S | particles | steps | lifetime (s) | / shape, cap fit | / shape, line | / Popov, cap fit | / closed form | cap fit angle: first, mean, last (deg) | line angle: first, mean, last (deg) | footprint: first, last (mm) |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for line in sys.stdin:
    if not line.startswith("vapour-sim cap-life"): continue
    m = dict(re.findall(r"(\w+)=([^ \n]+)", line))
    f = lambda k: float(m[k])
    # the scene holds the sphere radius and the spacing to 1e-6 m (std::to_string): R0/dx as run
    r0 = (3 * f("volume") / (4 * math.pi)) ** (1 / 3)
    r0_dx = float("%.6f" % (1.00001 * r0)) / float("%.6f" % (r0 / f("r0_dx")))
    life = "%.1f" % f("measured")
    if f("stalled_at") > 0: life += " (stopped, %.0f %% left)" % (100 * f("stalled_at"))
    print("| %.1f | %.0f | %.2f | %.0f | %s | %s | %s | %.3f | %.3f | %.3f | %.3f | %.0f, %.0f, %.0f | %.0f, %.0f, %.0f | %.3f, %.3f |" % (
        f("volume") * 1e9, f("theta_e"), r0_dx, f("S"), m["particles"], m["steps"], life,
        f("ratio_cap"), f("ratio_line"), f("ratio_popov"), f("ratio_closed"),
        f("first_angle"), f("mean_angle"), f("last_angle"), f("first_line"), f("mean_line"), f("last_line"),
        f("first_footprint") * 1e3, f("last_footprint") * 1e3))
'
[[ -f "$out/confined.txt" ]] && python3 -c '
import re, sys
print()
print("| drop radius (mm) | R/dx | corner particles | plate particles | corner / plate, equal volume | images, walls >> R |")
print("|---|---|---|---|---|---|")
for line in open(sys.argv[1]):
    if not line.startswith("vapour-sim confined"): continue
    m = dict(re.findall(r"(\w+)=([^ \n]+)", line))
    r = float(m["radius"])
    print("| %.2f (walls %.0fR tall) | %s | %s | %s | %.3f | %.3f |" % (r * 1e3, 0.3e-3 / r, m["per_radius"],
          m["corner_particles"], m["flat_particles"], float(m["ratio"]), float(m["images"])))
' "$out/confined.txt"
true
