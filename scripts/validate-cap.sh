#!/usr/bin/env bash
# Spherical-cap check: where tension dominates gravity the settled drop is a spherical cap, so
# the cap of the measured angle and base radius holds the drop's volume; with full gravity a
# larger drop flattens. Level plate, dx = 0.2 mm, c = 2e-5 N, threshold ramp 15, averaged over
# the second half of T_END s. Prints a Markdown table.
# SETS adds options to every run, e.g. SETS="--set fluid.solver=dfsph".
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=build/release/cli/droplet
out=${OUT:-/tmp/droplet-validate/cap}
t_end=${T_END:-0.6}
mkdir -p "$out"
echo "| radius (mm) | gravity (m/s²) | angle (deg) | base radius a (mm) | height h (mm) | h/a | cap volume / particle volume | contact particles |"
echo "|---|---|---|---|---|---|---|---|"
for run in "1.0e-3 0.981" "1.0e-3 9.81" "1.5e-3 9.81" "1.5e-3 0.981"; do
  set -- $run
  radius=$1 g=$2
  dir="$out/r${radius}_g${g}"
  lift=$(awk -v r="$radius" 'BEGIN { printf "%.6g", r + 1e-4 }')
  cat > "$dir.yaml" <<YAML
name: cap
time: { end: $t_end, output_interval: 0.02 }
domain: { min: [-0.02, -0.02, -0.01], max: [0.02, 0.02, 0.02] }
fluid: { particle_spacing: 2.0e-4, gravity: [0, 0, -$g] }
model: { tension_c: 2.0e-5, tension_threshold_ramp: 15, remove_net_tension: true, evaporation_temperature: 100 }
air: { temperature: 20 }
drops: [ { radius: $radius, position: [0, 0, $lift], temperature: 20 } ]
surfaces: [ { slope_deg: 0, length: 0.03, width: 0.03, temperature: 20 } ]
YAML
  OMP_WAIT_POLICY=PASSIVE "$droplet" run "$dir.yaml" -q -o "$dir" --set threads=1 ${SETS:-} > "$dir.log" 2>&1 ||
    { echo "| $radius | $g | run failed: $(tail -1 "$dir.log") |"; continue; }
  awk -F, -v t_end="$t_end" -v r="$radius" -v g="$g" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    $col["time"] >= t_end / 2 && $col["contact_angle_deg"] != "nan" {
      n++; th += $col["contact_angle_deg"]; a += $col["base_radius"]; h += $col["height"]
      v += $col["volume"]; cp += $col["contact_particles"]
    }
    END {
      th /= n; a /= n; h /= n; v /= n
      cap = 3.14159265358979 * h * (3 * a * a + h * h) / 6
      printf "| %.1f | %s | %.1f | %.2f | %.2f | %.2f | %.2f | %.0f |\n", 1e3 * r, g, th, 1e3 * a, 1e3 * h, h / a, cap / v, cp / n
    }' "$dir/series.csv"
done
