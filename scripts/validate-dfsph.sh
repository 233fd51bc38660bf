#!/usr/bin/env bash
# Water at rest in a tank (fluid.solver: wcsph against dfsph): a 10 mm cube of water in an
# open box of five plates, no tension, drag or heat, at three spacings (1, 0.67, 0.5 mm: 10, 15
# and 20 lattice sites across the 10 mm tank, the outer ones dx/2 from each wall). After
# T_SETTLE s, every frame up to T_END s is measured:
#   - the density error of the interior (particles more than 2h from every wall and from the
#     free surface, whose kernel deficit is not an error): mean |rho - rho0| / rho0 and the
#     largest; of the layer within 2h of a wall (all but the free surface): the mean excess
#     max(rho - rho0, 0) / rho0 (dfsph's own measure) and the largest |rho - rho0| / rho0;
#   - the hydrostatic pressure: the slope of the layer means (layers dx thick, from 2h above the
#     floor to 2h below the top) against depth, over rho0 g (1 is exact);
#   - the column's mean height against the seeded one (settling of the lattice).
# The reference is rho0 g depth (no tuning); the tolerance of dfsph is fluid.density_tolerance
# (0.1 % of rho0 by default, on the mean excess). Prints a Markdown table (docs/validation.md).
# SOLVERS, SPACINGS, T_SETTLE, T_END choose the runs; SETS adds options to every run (e.g.
# SETS="--set fluid.max_time_step=2e-4"); DROPLET names another binary.
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=${DROPLET:-build/release/cli/droplet}
out=${OUT:-/tmp/droplet-validate/dfsph}
t_settle=${T_SETTLE:-0.1}
t_end=${T_END:-0.2}
spacings=${SPACINGS:-"1.0e-3 6.6667e-4 5.0e-4"}
solvers=${SOLVERS:-"wcsph dfsph"}
mkdir -p "$out"
echo "| solver | dx (mm) | particles | steps | mean dt (s) | wall (s) | interior mean \|ρ−ρ0\|/ρ0 | interior max | wall layer mean excess | wall layer max | dp/dz / ρ0 g | height / seeded |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for dx in $spacings; do
  for solver in $solvers; do
    dir="$out/${solver}_dx$dx"
    cat > "$dir.yaml" <<YAML
name: tank
time: { end: $t_end, output_interval: 0.01 }
domain: { min: [-0.02, -0.02, -0.02], max: [0.04, 0.04, 0.04] }
fluid: { particle_spacing: $dx, solver: $solver }
model: { tension_c: 0.0, drag_kr: 0.0, conductivity_k: 0.0, evaporation_temperature: 100 }
air: { temperature: 20 }
collision: { backend: bullet }
drops:
  - { shape: box, position: [0.005, 0.005, 0.005], size: [0.0100001, 0.0100001, 0.0100001], temperature: 20 }
surfaces:
  - { slope_deg: 0, length: 0.018, width: 0.018, position: [0.005, 0.005, -0.000001], conductivity_l: 0 }
  - { slope_deg: 0, length: 0.02, width: 0.018, position: [-0.000001, 0.005, 0.008], rotation_deg: [0, 90, 0], conductivity_l: 0 }
  - { slope_deg: 0, length: 0.02, width: 0.018, position: [0.010001, 0.005, 0.008], rotation_deg: [0, -90, 0], conductivity_l: 0 }
  - { slope_deg: 0, length: 0.018, width: 0.02, position: [0.005, -0.000001, 0.008], rotation_deg: [-90, 0, 0], conductivity_l: 0 }
  - { slope_deg: 0, length: 0.018, width: 0.02, position: [0.005, 0.010001, 0.008], rotation_deg: [90, 0, 0], conductivity_l: 0 }
YAML
    start=$(date +%s.%N)
    # ascii frames: the Python below reads them as text (binary is the default).
    OMP_WAIT_POLICY=PASSIVE "$droplet" run "$dir.yaml" -q --overwrite -o "$dir" --set threads=1 --set output.frames=ascii ${SETS:-} > "$dir.log" 2>&1 ||
      { echo "| $solver | $dx | run failed: $(tail -1 "$dir.log") |"; continue; }
    wall=$(echo "$(date +%s.%N) - $start" | bc)
    python3 - "$dir" "$dx" "$solver" "$t_settle" "$wall" <<'PY'
import glob, re, sys
folder, dx, solver, t_settle, wall = sys.argv[1], float(sys.argv[2]), sys.argv[3], float(sys.argv[4]), float(sys.argv[5])
rho0, g, h = 1000.0, 9.81, 1.3 * dx
log = open(folder + ".log").read()
steps = int(re.search(r"(\d+) steps", log).group(1))
t_done = float(re.search(r"done: t = ([0-9.e+-]+) s", log).group(1))
def arrays(path):
    text = open(path).read()
    out = {}
    for m in re.finditer(r'<DataArray[^>]*Name="(\w+)"[^>]*>(.*?)</DataArray>', text, re.S):
        out[m.group(1)] = [float(v) for v in m.group(2).split()]
    pts = re.search(r"<Points>\s*<DataArray[^>]*>(.*?)</DataArray>", text, re.S).group(1).split()
    out["z"] = [float(v) for v in pts[2::3]]
    return out
times = [float(t) for t in re.findall(r'timestep="([0-9.e+-]+)"', open(folder + "/droplet.pvd").read())]
files = sorted(glob.glob(folder + "/frames/frame_*.vtp"))
z0 = None
err_sum = err_n = 0
err_max = 0.0
wall_sum = wall_n = 0
wall_max = 0.0
height = frames = 0
layers = {}
for t, f in zip(times, files):
    a = arrays(f)
    n = len(a["z"])
    mean_z = sum(a["z"]) / n
    if z0 is None:
        z0 = mean_z
    if t < t_settle - 1e-9:
        continue
    frames += 1
    height += mean_z
    top = sorted(a["z"])[int(0.99 * n)]  # the free surface, a stray particle apart
    for z, rho, p, d in zip(a["z"], a["density"], a["pressure"], a["wall_distance"]):
        if z > top - 2 * h:
            continue
        e = abs(rho - rho0) / rho0
        if 0 <= d < 2 * h:
            wall_sum += max(rho - rho0, 0.0) / rho0; wall_n += 1; wall_max = max(wall_max, e)
        else:
            err_sum += e; err_n += 1; err_max = max(err_max, e)
        if 2 * h < z < top - 2 * h:
            k = int(z / dx)
            s = layers.setdefault(k, [0.0, 0])
            s[0] += p; s[1] += 1
xs = [-(k + 0.5) * dx for k in layers]
ys = [s[0] / s[1] for s in layers.values()]
m = len(xs)
mx, my = sum(xs) / m, sum(ys) / m
slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
print(f"| {solver} | {dx * 1e3:.1f} | {len(a['z'])} | {steps} | {t_done / steps:.3g} | {wall:.0f} | "
      f"{err_sum / err_n:.2e} | {err_max:.2e} | {wall_sum / wall_n:.2e} | {wall_max:.2e} | {slope / (rho0 * g):.3f} | {height / frames / z0:.4f} |")
PY
  done
done
