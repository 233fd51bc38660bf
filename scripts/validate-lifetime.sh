#!/usr/bin/env bash
# Whole lives of evaporating drops (model.evaporation_form: diffusion, docs/model.md 5b) against
# the diffusion-limited rate of the shape they have: at every 20th step the spherical cap of the
# liquid's volume and its fitted contact angle evaporates at Popov's exact total (2005; Hu &
# Larson's fit within 2.3 % of it below 90 deg), a ball on the plate at 4 pi R ln 2; the
# reference lifetime is the sum of the mass lost over that rate, to 90 % of the mass gone.
# Runs DISABLED_LifetimeSweep of tests/test_diffusion_evaporation.cpp for the cases
# "radius,spacing,S;..." of LIFETIME_CASES (default below: one drop, S = 5e3, 1e4, 2e4 at R/5 and
# S = 2e4 at R/7 and R/10) and prints the table of docs/validation.md, "Lifetimes".
set -euo pipefail
cd "$(dirname "$0")/.."
test_binary=${TEST_BINARY:-build/release/tests/test_diffusion_evaporation}
cases=${LIFETIME_CASES:-"0.5e-3,1e-4,5e3;0.5e-3,1e-4,1e4;0.5e-3,1e-4,2e4;0.5e-3,7.07e-5,2e4;0.5e-3,5e-5,2e4"}
LIFETIME_CASES="$cases" "$test_binary" --gtest_also_run_disabled_tests \
  --gtest_filter='DiffusionEvaporation.DISABLED_LifetimeSweep' |
  python3 -c '
import re, sys
print("| drop radius (mm) | spacing | S | steps | lifetime (s) | reference (s) | ratio | mean angle (deg) |")
print("|---|---|---|---|---|---|---|---|")
for line in sys.stdin:
    if not line.startswith("vapour-sim lifetime"): continue
    m = dict(re.findall(r"(\w+)=([^ \n]+)", line))
    r, dx = float(m["radius"]), float(m["dx"])
    print("| %.2f | R/%.1f | %.0f | %s | %.1f | %.1f | %.3f | %.0f |" % (r * 1e3, r / dx, float(m["S"]),
          m["steps"], float(m["measured"]), float(m["reference"]), float(m["ratio"]), float(m["mean_angle"])))
'
