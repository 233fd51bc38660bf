#!/usr/bin/env bash
# The vapour field's flux along the radius of a sessile cap (docs/model.md 5b) against Popov's
# exact local flux (2005) and Deegan et al.'s (1997) J ~ (1 - r^2/a^2)^(-lambda), lambda =
# (pi - 2 theta) / (2 pi - 2 theta): frozen caps of contact radius 1 mm on an open level plate,
# exact level sets ("exact") and lattice caps of particles ("particles", a = the contact radius
# of their volume), at 30, 45, 60, 90 deg and R/5, R/10, R/20. Runs DISABLED_ProfileSweep of
# tests/test_vapour_field.cpp (its "vapour profile" lines: the grid's flux per area in five
# rings of r/a and Popov's J averaged over the same rings) and prints the Markdown table of
# docs/validation.md, "Vapour field: the flux along the radius". lambda is fitted by least
# squares to ln J at the rings' middles, for the grid's rings and Popov's ring means alike
# (Popov's J is not a pure power law, so its own fit is the like-for-like figure). One thread.
set -euo pipefail
cd "$(dirname "$0")/.."
test_binary=${TEST_BINARY:-build/release/tests/test_vapour_field}
raw=${RAW:-$(mktemp)}
OMP_WAIT_POLICY=PASSIVE nice "$test_binary" --gtest_also_run_disabled_tests \
  --gtest_filter='VapourField.DISABLED_ProfileSweep' >"$raw"
python3 -c '
import math, re, sys
rows = {}
for line in sys.stdin:
    if not line.startswith("vapour profile shape="): continue
    m = dict(re.findall(r"(\w+)=([^ ]+)", line))
    key = (float(m["theta"]), m["shape"].replace("cap-", ""), int(m["cells_per_radius"]))
    rows.setdefault(key, []).append({k: float(m[k]) for k in ("r_over_a", "flux", "popov", "inside", "inside_popov")})
def fit(xs, ys):
    pairs = [(x, math.log(y)) for x, y in zip(xs, ys) if y > 0]  # a ring with no link: left out
    xs, ys = [p[0] for p in pairs], [p[1] for p in pairs]
    n = len(xs); mx = sum(xs) / n; my = sum(ys) / n
    return -sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
print("| angle (deg) | cap | spacing | J / J_Popov in rings of r/a: 0-0.2, 0.2-0.4, 0.4-0.6, 0.6-0.8, 0.8-1 | share inside 0.6 a, 0.8 a: grid (Popov) | λ fitted: grid, Popov | Deegan λ |")
print("|---|---|---|---|---|---|---|")
for key in sorted(rows, key=lambda k: (k[0], k[1], k[2])):
    th, shape, per = key
    rs = rows[key]
    x = [math.log(1 - r["r_over_a"] ** 2) for r in rs]
    t = math.radians(th)
    print("| %.0f | %s | R/%d | %s | %.3f (%.3f), %.3f (%.3f) | %.3f, %.3f | %.3f |" % (
        th, shape, per, ", ".join("%.2f" % (r["flux"] / r["popov"]) for r in rs),
        rs[2]["inside"], rs[2]["inside_popov"], rs[3]["inside"], rs[3]["inside_popov"],
        fit(x, [r["flux"] for r in rs]), fit(x, [r["popov"] for r in rs]),
        (math.pi - 2 * t) / (2 * math.pi - 2 * t)))
' <"$raw"
