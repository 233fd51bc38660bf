#!/usr/bin/env bash
# The vapour field of evaporation by diffusion (docs/model.md 5b) on frozen drops made of
# particles on the lattice (a spherical cap of contact radius 1 mm on an open level plate, the
# colour and the wall mirror images as in a run): its total flux against Popov's exact total
# (2005) and Hu & Larson's fit (2002), pi a D dc (0.27 theta^2 + 1.30), at R/5, R/10 and R/20.
# a is the contact radius of the lattice cap's volume. Runs the DISABLED_ParticleCapSweep of
# tests/test_vapour_field.cpp (it prints one "vapour shape=cap-particles" line per case) and
# prints the Markdown table of docs/validation.md, "Vapour field: particle caps".
set -euo pipefail
cd "$(dirname "$0")/.."
test_binary=${TEST_BINARY:-build/release/tests/test_vapour_field}
OMP_WAIT_POLICY=PASSIVE "$test_binary" --gtest_also_run_disabled_tests \
  --gtest_filter='VapourField.DISABLED_ParticleCapSweep' |
  python3 -c '
import math, re, sys
def popov_f(theta):
    # Popov (2005): f = sin/(1+cos) + 4 int_0^inf (1+cosh(2 theta t))/sinh(2 pi t) tanh((pi-theta) t) dt
    n, top = 20000, 12.0
    s = 0.0
    for k in range(1, n + 1):
        t = (k - 0.5) * top / n
        s += (1 + math.cosh(2 * theta * t)) / math.sinh(2 * math.pi * t) * math.tanh((math.pi - theta) * t)
    return math.sin(theta) / (1 + math.cos(theta)) + 4 * s * top / n
rows = {}
for line in sys.stdin:
    m = dict(re.findall(r"(\w+)=([^ ]+)", line)) if line.startswith("vapour shape=cap-particles") else None
    if not m or "ratio" not in m: continue
    th = float(m["theta"]); r = float(m["ratio"])
    hl = r * popov_f(math.radians(th)) / (0.27 * math.radians(th) ** 2 + 1.30)
    rows.setdefault(th, []).append((int(m["cells_per_radius"]), int(m["particles"]), r, hl))
print("| angle (deg) | spacing | particles | flux / Popov | flux / Hu & Larson |")
print("|---|---|---|---|---|")
for th in sorted(rows):
    for per, n, r, hl in rows[th]:
        print("| %.0f | R/%d | %d | %.3f | %s |" % (th, per, n, r, "%.3f" % hl if th <= 90 else "– (fit for θ ≤ 90°)"))
'
