#!/usr/bin/env bash
# Evaporative cooling (issue 16): a 1 uL drop (R0 = 0.62 mm) of scenes/evaporating_sessile.yaml
# with model.heat_form: physical, seeded at the air's temperature (35 degC, 50 % relative
# humidity unless AIR / HUMIDITY say otherwise) on an insulating plate (conductance 0), heat
# from the still air by conduction on the vapour grid (air.heat_transfer: 0, docs/model.md
# 5c). It cools until the conducted heat pays for the latent heat. series.csv's
# temp_surface_mean against the still-air wet bulb and the other forms of tools/wet_bulb,
# at R0/dx 5, 7, 10 and S = 1e4, plus S = 1e3 at R0/dx 5 (CASES: a list of "dx S end", dx in m,
# end the flow time in s; DROPLET another binary). Settled: the mean, min and max over the frames from
# 100 s of physical time on; "within 0.1 K from": the first frame's physical time from which
# every frame lies within 0.1 K of the still-air wet bulb; the largest temp_mean -
# temp_surface_mean and temp_max - temp_min of the settled frames. One run each, one thread, niced.
# A run that fails gets a row with its error. Prints a Markdown table (docs/validation.md,
# "Evaporative cooling"). About 3 min on one core, most of it at R0/dx 10.
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=${DROPLET:-build/release/cli/droplet}
tool=${WET_BULB:-build/release/tools/wet_bulb}
air=${AIR:-35}
humidity=${HUMIDITY:-0.5}
cases=${CASES:-"1.24e-4 1e4 0.03;8.86e-5 1e4 0.03;6.2e-5 1e4 0.03;1.24e-4 1e3 0.3"}
out=${OUT:-/tmp/droplet-wet-bulb-$UID}
read -r _ _ still adiabatic psychrometer stull < <("$tool" --air "$air" --humidity "$humidity")
echo "Air $air degC, RH $humidity: still air $still, adiabatic saturation $adiabatic," \
  "ventilated psychrometer $psychrometer, Stull 2011 $stull degC. Load: $(cut -d' ' -f1-3 /proc/loadavg)."
echo
echo "| R0/dx | dx (mm) | S | particles (start, end) | physical time (s) | temp_surface_mean settled: mean, min, max (°C) | − still air (K) | within 0.1 K from (s) | temp_mean − temp_surface_mean (K) | temp_max − temp_min (K) | wall (s) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
IFS=';' read -ra rows <<<"$cases"
for row in "${rows[@]}"; do
  read -r dx scale end <<<"$row"
  dir="$out/dx$dx-S$scale"
  mkdir -p "$out"
  lift=$(awk -v dx="$dx" 'BEGIN { printf "%.6g", 0.62e-3 + dx / 2 }')
  start=$(date +%s.%N)
  OMP_WAIT_POLICY=PASSIVE nice "$droplet" run scenes/evaporating_sessile.yaml -o "$dir" --overwrite -q \
    --threads 1 --set fluid.particle_spacing="$dx" --set model.heat_form=physical \
    --set model.evaporation_time_scale="$scale" --set air.temperature="$air" \
    --set air.relative_humidity="$humidity" --set "drops.0.position=[0, 0, $lift]" \
    --set drops.0.temperature="$air" --set surfaces.0.temperature="$air" \
    --set surfaces.0.conductance=0 --set time.end="$end" \
    --set time.output_interval="$(awk -v e="$end" 'BEGIN { print e / 60 }')" >/dev/null 2>"$dir.err" ||
    echo "| $dx | S = $scale | failed: $(grep -o 'simulation blew up at t = [0-9.e-]* s' "$dir.err" || head -c 200 "$dir.err") |"
  wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.0f", b - a }')
  awk -F, -v dx="$dx" -v s="$scale" -v ref="$still" -v wall="$wall" '
    NR == 1 { for (c = 1; c <= NF; ++c) col[$c] = c; next }
    {
      n = NR - 1; t[n] = $col["physical_time"]; ts[n] = $col["temp_surface_mean"]
      tm[n] = $col["temp_mean"]; p[n] = $col["particles"]; sp[n] = $col["temp_max"] - $col["temp_min"]
    }
    END {
      sum = 0; k = 0; lo = 1e9; hi = -1e9; gap = 0; spread = 0
      for (i = 1; i <= n; ++i) if (t[i] >= 100 && ts[i] == ts[i]) {
        sum += ts[i]; ++k; lo = ts[i] < lo ? ts[i] : lo; hi = ts[i] > hi ? ts[i] : hi
        d = tm[i] - ts[i]; gap = (d < 0 ? -d : d) > gap ? (d < 0 ? -d : d) : gap
        spread = sp[i] > spread ? sp[i] : spread
      }
      from = "never"
      for (i = n; i >= 1; --i) { d = ts[i] - ref; if (d > 0.1 || d < -0.1 || ts[i] != ts[i]) break; from = sprintf("%.0f", t[i]) }
      printf "| %.1f | %.4f | %g | %d, %d | %.0f | %.3f, %.3f, %.3f | %+.3f | %s | %.4f | %.3f | %s |\n",
        0.62e-3 / dx, dx * 1e3, s, p[1], p[n], t[n], sum / k, lo, hi, sum / k - ref, from, gap, spread, wall
    }' "$dir/series.csv"
done
