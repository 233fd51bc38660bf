#!/usr/bin/env bash
# Sessile drops with model.tension_form: physical against the axisymmetric Young-Laplace
# equation (tools/young_laplace): a 1 mm sphere of water (gamma = 0.072 N/m) seeded at rest on
# a level plate of Young's angle theta_e, run T_END s (0.1); over the frames of the second half
# (every 5 ms) the means of footprint_radius, height (the cap fit's) and line_angle_deg (frames
# where it is not nan), against young_laplace's base radius and height for the same volume,
# angle and gravity. The Bond number rho g R0^2 / gamma is set by the gravity (GRAVITIES, m/s^2;
# 9.81 gives 0.136). ANGLES (deg) and SPACINGS (R0/dx) as below. A run whose drop leaves the
# plate or loses particles says so. Prints a Markdown table (docs/validation.md, "Sessile drops
# against Young-Laplace"). About 1 min per run at R0/dx = 6, 4 min at 9 (one core). ALPHA sets
# fluid.viscosity_alpha (0.2, the default): at 0.02 the drop spreads past its angle and stops
# where it recoils, which measures the pairwise form's static window.
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=${DROPLET:-build/release/cli/droplet}
young_laplace=${YOUNG_LAPLACE:-build/release/tools/young_laplace}
out=${OUT:-/tmp/droplet-validate/physical-sessile}
angles=${ANGLES:-"45 90 135"}
spacings=${SPACINGS:-"6 9"}
gravities=${GRAVITIES:-"9.81"}
t_end=${T_END:-0.1}
force=${FORCE:-pairwise}  # physical_force
wall=${WALL:-consistent}   # fluid.wall_pressure (the pairs need the consistent push, docs/model.md 3b)
alpha=${ALPHA:-0.2}        # fluid.viscosity_alpha: 0.02 lets the pairwise drop overshoot (its static window, docs/validation.md)
density=${DENSITY:-summation}  # fluid.density_form (continuity: carried, docs/model.md 1)
mkdir -p "$out"
echo "| θ_e (deg) | Bo | R0/dx | particles | frames on the plate | footprint radius / YL | height / YL | line_angle_deg (frames) | cap fit angle (deg) | KE / (m g R0), last | state at the end |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for g in $gravities; do
  for angle in $angles; do
    for ratio in $spacings; do
      dx=$(awk -v r="$ratio" 'BEGIN { printf "%.17g", 1e-3 / r }')
      lift=$(awk -v d="$dx" 'BEGIN { printf "%.17g", 1.00001e-3 + d / 2 }')
      dir="$out/a${angle}_g${g}_r${ratio}_al${alpha}_${force}_${wall}_${density}"
      cat > "$dir.yaml" <<YAML
name: physical-sessile
threads: 1
time: { end: $t_end, output_interval: 0.005 }
domain: { min: [-0.012, -0.012, -0.004], max: [0.012, 0.012, 0.012] }
fluid: { particle_spacing: $dx, gravity: [0, 0, -$g], wall_pressure: $wall, viscosity_alpha: $alpha, density_form: $density }
model: { tension_form: physical, physical_force: $force, surface_tension: 0.072, evaporation_temperature: 100 }
air: { temperature: 20 }
drops: [ { radius: 1.00001e-3, position: [0, 0, $lift], temperature: 20 } ]
surfaces: [ { slope_deg: 0, length: 0.02, width: 0.02, temperature: 20, contact_angle_deg: $angle } ]
YAML
      OMP_WAIT_POLICY=PASSIVE "$droplet" run "$dir.yaml" -q --overwrite -o "$dir" > "$dir.log" 2>&1 ||
        { echo "| $angle | | $ratio | run failed: $(tail -1 "$dir.log") |"; continue; }
      # The volume of the particles: N dx^3, the sphere's as seeded.
      reference=$("$young_laplace" --volume "$(awk -v r=1e-3 'BEGIN { printf "%.10g", 4.18879020478639 * r * r * r }')" \
        --angle "$angle" --g "$g")
      python3 - "$dir/series.csv" "$t_end" "$angle" "$g" "$ratio" $reference <<'PY'
import csv, math, sys
path, t_end, angle, g, ratio = sys.argv[1], float(sys.argv[2]), sys.argv[3], float(sys.argv[4]), sys.argv[5]
base, height, bond = float(sys.argv[6]), float(sys.argv[7]), float(sys.argv[11])
rows = list(csv.DictReader(open(path)))
half = [r for r in rows if float(r["time"]) >= 0.5 * t_end - 1e-9]
on = [r for r in half if int(r["contact_particles"]) > 0]
def mean(key, rs):
    v = [float(r[key]) for r in rs if r[key] != "nan"]
    return (sum(v) / len(v), len(v)) if v else (float("nan"), 0)
foot, _ = mean("footprint_radius", on)
top, _ = mean("height", on)
line, n_line = mean("line_angle_deg", on)
cap, _ = mean("contact_angle_deg", on)
last = rows[-1]
mgr = 1000.0 * 4.18879020478639e-9 * 9.81 * 1e-3  # m g R0 of the 1 mm drop, g = 9.81 as the scale
lost = int(rows[0]["particles"]) - int(last["particles"])
if int(last["contact_particles"]) == 0:
    state = f"off the plate (centroid {1e3 * float(last['centroid_z']):.1f} mm up)"
elif lost > 0:
    state = f"{lost} particles lost"
else:
    state = f"on the plate, {last['contact_particles']} contact particles"
print(f"| {angle} | {bond:.3f} | {ratio} | {rows[0]['particles']} | {len(on)} of {len(half)} | "
      f"{foot / base:.3f} | {top / height:.3f} | {line:.1f} ({n_line}) | {cap:.1f} | "
      f"{float(last['kinetic_energy']) / mgr:.1e} | {state} |")
PY
    done
  done
done
