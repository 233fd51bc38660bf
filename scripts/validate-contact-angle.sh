#!/usr/bin/env bash
# Contact angle against Abe's c on a level plate: a 1 mm drop at dx = 0.2 mm (R/5), settling
# for T_END s, angle averaged over the second half with its standard error. Prints a Markdown
# table. Usage: scripts/validate-contact-angle.sh [RAMP ...]   (default: 0 15)
# FORM=conservative runs the pairwise cohesion of docs/model.md §3 instead of the paper's force,
# with ADHESION its model.tension_wall_adhesion; WALL=consistent sets fluid.wall_pressure.
# Each run is one thread; OMP_WAIT_POLICY=PASSIVE so that runs beside other work do not spin.
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=${DROPLET:-build/release/cli/droplet}
out=${OUT:-/tmp/droplet-validate/contact-angle}
t_end=${T_END:-0.6}
cs=${CS:-"1e-5 2e-5 4e-5 7e-5 1e-4 1.5e-4"}
spacing=${SPACING:-2.0e-4}
radius=${RADIUS:-1.0e-3}
form=${FORM:-paper}
adhesion=${ADHESION:-0}
wall=${WALL:-mirror}
ramps=("$@"); [ ${#ramps[@]} -eq 0 ] && ramps=(0 15)
mkdir -p "$out"
scene="$out/level.yaml"
lift=$(awk -v r="$radius" -v d="$spacing" 'BEGIN { printf "%.6g", r + d / 2 }')
cat > "$scene" <<YAML
name: level-plate
time: { end: $t_end, output_interval: 0.02 }
domain: { min: [-0.02, -0.02, -0.01], max: [0.02, 0.02, 0.02] }
fluid: { particle_spacing: $spacing }
model: { remove_net_tension: true, evaporation_temperature: 100 }
air: { temperature: 20 }
drops: [ { radius: $radius, position: [0, 0, $lift], temperature: 20 } ]
surfaces: [ { slope_deg: 0, length: 0.03, width: 0.03, temperature: 20 } ]
YAML
echo "| ramp | c (N) | angle (deg) | s.e. | base radius (mm) | height (mm) | contact particles | mean speed (mm/s) | KE 2nd/1st quarter of averaging window | centroid drift (mm) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for ramp in "${ramps[@]}"; do
  for c in $cs; do
    dir="$out/${form}_a${adhesion}_${wall}_ramp${ramp}_c${c}"
    OMP_WAIT_POLICY=PASSIVE "$droplet" run "$scene" -q -o "$dir" --set threads=1 \
      --set model.tension_c="$c" --set model.tension_threshold_ramp="$ramp" \
      --set model.tension_form="$form" --set model.tension_wall_adhesion="$adhesion" \
      --set fluid.wall_pressure="$wall" \
      > "$dir.log" 2>&1 ||
      { echo "| $ramp | $c | run failed: $(tail -1 "$dir.log") |"; continue; }
    awk -F, -v t_end="$t_end" -v ramp="$ramp" -v c="$c" '
      NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
      NR == 2 { x0 = $col["centroid_x"]; y0 = $col["centroid_y"] }
      { t = $col["time"]; x = $col["centroid_x"]; y = $col["centroid_y"] }
      t >= t_end / 2 {
        a = $col["contact_angle_deg"]
        if (a != "nan") { n++; s += a; ss += a * a }
        if (a != "nan") { b += $col["base_radius"]; h += $col["height"]; nb++ }; k++
        cp += $col["contact_particles"]; v += $col["speed_mean"]
        if (t < 3 * t_end / 4) { ke1 += $col["kinetic_energy"]; n1++ } else { ke2 += $col["kinetic_energy"]; n2++ }
      }
      END {
        mean = s / n; var = (ss / n - mean * mean) * n / (n - 1); if (var < 0) var = 0
        # Frames 0.02 s apart are correlated; this is the naive standard error.
        printf "| %s | %s | %.1f | %.1f | %.2f | %.2f | %.0f | %.1f | %.2f | %.3f |\n", ramp, c,
               mean, sqrt(var / n), 1e3 * b / nb, 1e3 * h / nb, cp / k, 1e3 * v / k,
               (ke2 / n2) / (ke1 / n1), 1e3 * sqrt((x - x0)^2 + (y - y0)^2)
      }' "$dir/series.csv"
  done
done
