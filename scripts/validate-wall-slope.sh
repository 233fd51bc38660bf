#!/usr/bin/env bash
# What the wall's viscous stress (fluid.wall_slip) does to the physical form's drop on a slope:
# scenes/physical_sessile.yaml (1 mm water drop, gamma 0.072 N/m, theta_e 90 deg) with gravity
# tilted 30 deg along +x (g sin 30 = 4.905 m/s^2), the plate 70 mm long, 0.1 s, one thread, one
# run per case: free (the default) at R0/dx 6 and 9, no_slip at 6 (viscosity_alpha 0.2 and
# 0.02) and at 9 (the scene's own spacing), and no_slip with fluid.wall_density: layered at 6 and
# 9; a case is wall:R0/dx:alpha[:wall_density]. From each run's series.csv: the centroid's speed
# along the slope and its mean acceleration over two windows (least squares over the frames,
# every 5 ms), against g sin 30. Prints a Markdown table (docs/validation.md, "The physical form's drop on a 30 deg
# slope"). About 3 min a run at R0/dx 6 or 9 on a loaded core.
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=${DROPLET:-build/release/cli/droplet}
out=${OUT:-build/validate-wall-slope}
cases=${CASES:-"free:6:0.2 free:9:0.2 no_slip:6:0.2 no_slip:6:0.02 no_slip:9:0.2 no_slip:6:0.2:layered no_slip:9:0.2:layered"}
geometry=(--set time.end=0.1 --set time.output_interval=0.005 --set surfaces.0.length=0.07
          --set "domain.min=[-0.04,-0.012,-0.004]" --set "domain.max=[0.04,0.012,0.012]"
          --set "fluid.gravity=[4.905,0,-8.495709211]" --threads 1 -q --overwrite)
echo "| wall | wall_density | R0/dx | α | v at 0.05 s (m/s) | v at 0.1 s (m/s) | a, 0.02–0.05 s (m/s²) | a, 0.05–0.1 s (m/s²) | a / g sin α, 0.05–0.1 s |"
echo "|---|---|---|---|---|---|---|---|---|"
for c in $cases; do
  IFS=: read -r slip ratio alpha density <<<"$c"
  density=${density:-continuum}
  dx=$(awk -v r="$ratio" 'BEGIN { printf "%.17g", 1e-3 / r }')
  z=$(awk -v r="$ratio" 'BEGIN { printf "%.17g", 1e-3 + 0.5e-3 / r }')
  dir="$out/${slip}_${ratio}_${alpha}_${density}"
  spacing=(--set fluid.particle_spacing="$dx" --set "drops.0.position=[0,0,$z]")
  [ "$ratio" != 9 ] || spacing=()  # the scene's own: dx = R0 / 9, the sphere dx/2 above the plate
  OMP_WAIT_POLICY=PASSIVE "$droplet" run scenes/physical_sessile.yaml -o "$dir" "${geometry[@]}" \
    "${spacing[@]}" --set fluid.wall_slip="$slip" --set fluid.viscosity_alpha="$alpha" \
    --set fluid.wall_density="$density" >/dev/null
  awk -F, -v slip="$slip" -v density="$density" -v ratio="$ratio" -v alpha="$alpha" '
    NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
    { t = $col["time"]; v = $col["velocity_x"]; n++; T[n] = t; V[n] = v
      if (t > 0.0475 && t < 0.0525) v05 = v
      vend = v }
    function fit(a, b,   i, k, st, sv, stt, stv) {
      k = 0; st = sv = stt = stv = 0
      for (i = 1; i <= n; ++i) if (T[i] >= a - 1e-4 && T[i] <= b + 1e-4) { k++; st += T[i]; sv += V[i]; stt += T[i] * T[i]; stv += T[i] * V[i] }
      return (stv - st * sv / k) / (stt - st * st / k) }
    END { a1 = fit(0.02, 0.05); a2 = fit(0.05, 0.1)
          printf "| %s | %s | %s | %s | %.4f | %.4f | %.3f | %.3f | %.3f |\n", slip, density, ratio, alpha, v05, vend, a1, a2, a2 / 4.905 }' "$dir/series.csv"
done
