#!/usr/bin/env bash
# A held drop on an imported CAD mesh with model.tension_form: physical: scenes/physical_cad.yaml
# (meshes/cad_part.stl tilted -30 deg about y so that its 30 deg ramp lies level, a 1 mm drop of
# water with theta_e = 90 deg, R0/dx = 6, 0.1 s, one thread). Over the frames of the second half
# the mean, range and count of line_angle_deg, the cap fit's angle, how far the centroid moved
# along the ramp, and the kinetic energy at the end against m g R0. Issue 14 asks 90 +- 5 deg
# at the line. Prints a Markdown table row (docs/validation.md, "Sessile drops against
# Young-Laplace", on the CAD part). About 2 min of one core. EXTRA: more --set arguments.
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=${DROPLET:-build/release/cli/droplet}
out=${OUT:-/tmp/droplet-validate/physical-cad}
OMP_WAIT_POLICY=PASSIVE "$droplet" run scenes/physical_cad.yaml --threads 1 -q --overwrite -o "$out" ${EXTRA:-} > "$out.log" 2>&1 ||
  { echo "run failed: $(tail -1 "$out.log")"; exit 1; }
echo "| mesh | θ_e (deg) | R0/dx | particles | line_angle_deg, mean (range, frames) | cap fit angle | centroid moved (µm) | KE / (m g R0), last |"
echo "|---|---|---|---|---|---|---|---|"
python3 - "$out/series.csv" "$out/scene.yaml" <<'PY'
import csv, math, re, sys
rows = list(csv.DictReader(open(sys.argv[1])))
# The angle, spacing and drop radius as run (scene.yaml of the output, EXTRA's --set included).
scene = open(sys.argv[2]).read()
def scene_value(key):
    return float(re.search(rf"^\s*{key}:\s*([-+0-9.eE]+)", scene, re.M).group(1))
angle, dx, radius = (scene_value(k) for k in ("contact_angle_deg", "particle_spacing", "radius"))
t_end = float(rows[-1]["time"])
half = [r for r in rows if float(r["time"]) >= 0.5 * t_end - 1e-9]
line = [float(r["line_angle_deg"]) for r in half if r["line_angle_deg"] != "nan"]
cap = [float(r["contact_angle_deg"]) for r in half if r["contact_angle_deg"] != "nan"]
first, last = half[0], rows[-1]
moved = math.dist([float(first[k]) for k in ("centroid_x", "centroid_y", "centroid_z")],
                  [float(last[k]) for k in ("centroid_x", "centroid_y", "centroid_z")])
mgr = 1000.0 * 4.0 / 3.0 * math.pi * radius**3 * 9.81 * radius
print(f"| cad_part.stl, tilted | {angle:g} | {radius / dx:.3g} | {last['particles']} | {sum(line) / len(line):.1f} "
      f"({min(line):.1f}-{max(line):.1f}, {len(line)}) | {sum(cap) / len(cap):.1f} | {1e6 * moved:.2f} | "
      f"{float(last['kinetic_energy']) / mgr:.1e} |")
PY
