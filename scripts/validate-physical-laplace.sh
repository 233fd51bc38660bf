#!/usr/bin/env bash
# Laplace pressure of a free drop with model.tension_form: physical: a 1 mm sphere of water
# (gamma = 0.072 N/m), no gravity, no solid, seeded on the lattice at rest, run 0.05 s; over
# the frames of the second half (t >= 0.025 s, every 5 ms) the mean pressure of the particles
# within R/2 of the centroid, against 2 gamma / R with R from the particles' volume
# (N dx^3 = 4/3 pi R^3; the ambient is 0), and the largest kinetic energy against
# 0.5 % of m g R (g = 9.81 m/s^2 as the scale). R/dx = 6, 9, 13. Prints a Markdown table
# (docs/validation.md, "Physical surface tension"). About 15 min of one core at R/dx = 13.
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=${DROPLET:-build/release/cli/droplet}
out=${OUT:-/tmp/droplet-validate/physical-laplace}
spacings=${SPACINGS:-"6 9 13"}
force=${FORCE:-csf}  # physical_force: the table in docs/validation.md is of csf
solver=${SOLVER:-wcsph}  # fluid.solver (dfsph: docs/validation.md, "The incompressible solver")
frame_interval=${FRAME_INTERVAL:-0.005}  # s; dfsph's pressure can alternate from step to step, so sample it often
mkdir -p "$out"
echo "| R/dx | particles | dx (mm) | p_in (Pa) | frame sd (Pa) | 2γ/R (Pa) | p_in / (2γ/R) | max KE / (m g R) |"
echo "|---|---|---|---|---|---|---|---|"
for ratio in $spacings; do
  dx=$(awk -v r="$ratio" 'BEGIN { printf "%.17g", 1e-3 / r }')
  dir="$out/r${ratio}_$solver"
  cat > "$dir.yaml" <<YAML
name: free-drop
threads: 1
time: { end: 0.05, output_interval: $frame_interval }
domain: { min: [-0.01, -0.01, -0.01], max: [0.01, 0.01, 0.01] }
fluid: { particle_spacing: $dx, gravity: [0, 0, 0], solver: $solver }
model: { tension_form: physical, physical_force: $force, surface_tension: 0.072, evaporation_temperature: 100 }
output: { frames: ascii }          # read back below as text
air: { temperature: 20 }
drops: [ { radius: 1.00001e-3, position: [0, 0, 0], temperature: 20 } ]
YAML
  OMP_WAIT_POLICY=PASSIVE "$droplet" run "$dir.yaml" -q --overwrite -o "$dir" > "$dir.log" 2>&1 ||
    { echo "| $ratio | run failed: $(tail -1 "$dir.log") |"; continue; }
  python3 - "$dir" "$dx" 0.072 "$ratio" <<'PY'
import glob, math, re, sys
out, dx, gamma, ratio = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
def arrays(path):
    text = open(path).read()
    found = {}
    for m in re.finditer(r'<DataArray type="\w+" Name="(\w+)" NumberOfComponents="(\d+)" '
                         r'format="ascii">\s*(.*?)\s*</DataArray>', text, re.S):
        v, k = [float(x) for x in m.group(3).split()], int(m.group(2))
        found[m.group(1)] = [v[i:i + k] for i in range(0, len(v), k)] if k > 1 else v
    return found
frames = sorted(glob.glob(out + "/frames/frame_*.vtp"))
rows = list(open(out + "/series.csv"))
head = rows[0].strip().split(",")
series = [dict(zip(head, r.strip().split(","))) for r in rows[1:]]
t_end = float(series[-1]["time"])
pressures, n, radius = [], 0, 0.0
for f, row in zip(frames, series):
    if float(row["time"]) < 0.5 * t_end - 1e-9: continue
    d = arrays(f)
    x, p = d["position"], d["pressure"]
    n = len(x)
    c = [sum(v[k] for v in x) / n for k in range(3)]
    radius = (3.0 * n * dx ** 3 / (4.0 * math.pi)) ** (1.0 / 3.0)
    inner = [p[i] for i in range(n) if math.dist(x[i], c) < 0.5 * radius]
    pressures.append(sum(inner) / len(inner) if inner else float("nan"))
kinetic = max(float(r["kinetic_energy"]) for r in series if float(r["time"]) >= 0.5 * t_end - 1e-9)
mean = sum(pressures) / len(pressures)
sd = (sum((q - mean) ** 2 for q in pressures) / len(pressures)) ** 0.5
laplace = 2.0 * gamma / radius
mgr = n * 1000.0 * dx ** 3 * 9.81 * radius
lost = int(series[0]["particles"]) - int(series[-1]["particles"])
if lost > 0:  # the drop did not hold together: no pressure to compare
    print(f"| {ratio} | {series[0]['particles']} | {1e3 * dx:.4f} | unstable: {lost} particles "
          f"lost by t = {t_end:.3f} s | | | | {kinetic / mgr:.1e} |")
    sys.exit(0)
print(f"| {ratio} | {n} | {1e3 * dx:.4f} | {mean:.1f} | {sd:.1f} | {laplace:.1f} | "
      f"{mean / laplace:.3f} | {kinetic / mgr:.1e} |")
PY
done
