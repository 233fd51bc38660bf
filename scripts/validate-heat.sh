#!/usr/bin/env bash
# Heat and evaporation (docs/validation.md): lifetime of a 1 mm drop at dx = 0.2 mm (R/5, 515
# particles) on a level plate against the air temperature, the plate temperature and the
# plate's conductivity l, plus the heat bookkeeping of the two neighbour rules. Prints Markdown.
# Needs build/release/cli/droplet and build/release/tests/test_heat_physics
# (cmake --build build/release --target droplet test_heat_physics).
# Usage: scripts/validate-heat.sh        env: OUT (run folder), T_END (s), TIME_SCALE
# Each run is one thread; OMP_WAIT_POLICY=PASSIVE so that runs beside other work do not spin.
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=build/release/cli/droplet
heat_tests=build/release/tests/test_heat_physics
out=${OUT:-/tmp/droplet-validate/heat}
t_end=${T_END:-0.4}
time_scale=${TIME_SCALE:-500}
interval=5.0e-4
mkdir -p "$out"
scene="$out/heat-base.yaml"
# The base case: drop 20 degC, evaporates at 30 degC, air 40 degC, plate 40 degC, l = 0.05.
# c = 4e-5 N holds the drop as a cap of about 55 degrees at R/5 (1e-5 spreads it into a film).
# The drop starts as a sphere touching the plate and lands while it heats (about 15 ms).
cat > "$scene" <<YAML
name: heat-base
threads: 1
time: { end: $t_end, output_interval: $interval }
domain: { min: [-0.01, -0.01, -0.005], max: [0.01, 0.01, 0.01] }
fluid: { particle_spacing: 2.0e-4 }
air: { temperature: 40 }
model: { tension_c: 4.0e-5, remove_net_tension: true, evaporation_temperature: 30,
         heat_time_scale: $time_scale, neighbour_heat_rule: paper }
collision: { backend: bullet }
drops: [ { radius: 1.0e-3, position: [0, 0, 1.1e-3], temperature: 20 } ]
surfaces:
  - { slope_deg: 0, length: 0.01, width: 0.01, temperature: 40, conductivity_l: 0.05 }
stop_when_evaporated: true
YAML

echo "Base scene \`$scene\` (written by this script):"
echo
echo '```yaml'
cat "$scene"
echo '```'
echo
echo "Each row ran \`OMP_WAIT_POLICY=PASSIVE $droplet run $scene -q -o $out/NAME --set threads=1\`"
echo "followed by the overrides in its first column. Lifetimes are the first output frame"
echo "(every $interval s) at which the first particle, 50 % and 100 % of the particles had"
echo "evaporated, counted from t = 0 (the landing is included); \`>\` means not reached by"
echo "time.end = $t_end s. Every source is at 20 degC or above; a run in which a particle"
echo "cooled below 20 degC (overshoot of the explicit update) would say so after its row."
echo

# run NAME OVERRIDE... : runs once per NAME and prints one table row.
declare -A done_rows
notes=()
row() {
  local name=$1; shift
  local sets=() shown=""
  for s in "$@"; do sets+=(--set "$s"); shown+="\`--set $s\` "; done
  [ -z "$shown" ] && shown="(base)"
  local dir="$out/$name"
  if [ -z "${done_rows[$name]:-}" ]; then
    OMP_WAIT_POLICY=PASSIVE "$droplet" run "$scene" -q -o "$dir" --set threads=1 "${sets[@]}" \
      > "$dir.log" 2>&1 || { echo "| $shown | run failed: $(tail -1 "$dir.log") |"; return; }
    rm -rf "$dir/frames"  # only series.csv is read; the frames are ~60 kB each
    done_rows[$name]=1
  fi
  local wall steps
  wall=$(sed -n 's/.* frames in \([0-9.e+-]*\) s wall.*/\1/p' "$dir.log")
  steps=$(sed -n 's/^done: .*, \([0-9]*\) steps,.*/\1/p' "$dir.log")
  awk -F, -v shown="$shown" -v wall="$wall" -v steps="$steps" -v t_end="$t_end" -v name="$name" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    NR == 2 { n0 = $col["particles"]; lo = $col["temp_min"] }
    {
      t = $col["time"]; e = $col["evaporated"]; left = $col["particles"]
      if (t1 == "" && e > 0) t1 = t
      if (t50 == "" && 2 * e >= n0) t50 = t
      if (t100 == "" && left == 0) t100 = t
      if (left > 0 && $col["temp_min"] < lo) lo = $col["temp_min"]
      if ($col["left_domain"] > 0) lost = $col["left_domain"]
      # After landing (15 ms), frames in which no particle touches the plate.
      if (t > 0.015 && left > 0) { frames++; if ($col["contact_particles"] == 0) hover++ }
    }
    END {
      s1 = t1 == "" ? sprintf("> %s", t_end) : sprintf("%.4f", t1)
      s50 = t50 == "" ? sprintf("> %s", t_end) : sprintf("%.4f", t50)
      s100 = t100 == "" ? sprintf("> %s (%d left)", t_end, left) : sprintf("%.4f", t100)
      note = (lost > 0) ? sprintf(" %d left the domain;", lost) : ""
      if (lo < 20) note = note sprintf(" cooled to %.3f degC, below every source;", lo)
      printf "| %s | %s | %s | %s | %.0f %% | %d | %.1f |%s\n", shown, s1, s50, s100,
             (frames > 0) ? 100 * hover / frames : 0, steps, wall, note
      print name, (t50 == "" ? 1e9 : t50), (t100 == "" ? 1e9 : t100) > "/dev/stderr"
    }' "$dir/series.csv" 2>> "$out/lifetimes.txt"
}

header() {
  printf '%s' "| overrides | first particle gone (s) | 50 % gone (s) | 100 % gone (s) "
  echo "| frames without plate contact after 15 ms | steps | wall (s) |"
  echo "|---|---|---|---|---|---|---|"
}

# monotonic TITLE NAME... : checks that both lifetimes fall strictly along the names.
monotonic() {
  local title=$1; shift
  local verdict
  verdict=$(awk -v names="$*" '
    { t50[$1] = $2; t100[$1] = $3 }
    END {
      n = split(names, k, " "); ok50 = ok100 = 1
      for (i = 2; i <= n; i++) {
        if (!(t50[k[i]] < t50[k[i - 1]])) ok50 = 0
        if (!(t100[k[i]] < t100[k[i - 1]])) ok100 = 0
      }
      printf "50 %%: %s, 100 %%: %s", ok50 ? "falls strictly" : "NOT monotonic",
             ok100 ? "falls strictly" : "NOT monotonic (or not reached)"
    }' "$out/lifetimes.txt")
  echo
  echo "$title: $verdict."
  echo
}

: > "$out/lifetimes.txt"
echo "### Lifetime against the air temperature (plate 40 degC, l = 0.05)"
echo
header
row air35 air.temperature=35
row base
row air50 air.temperature=50
monotonic "Air 35 -> 40 -> 50 degC" air35 base air50

echo "### Lifetime against the plate temperature (air 40 degC, l = 0.05)"
echo
header
row plate20 surfaces.0.temperature=20
row base
row plate60 surfaces.0.temperature=60
monotonic "Plate 20 -> 40 -> 60 degC" plate20 base plate60

echo "### Lifetime against the plate's conductivity l (hot plate 60 degC, air 40 degC)"
echo
header
row plate60_l0.02 surfaces.0.temperature=60 surfaces.0.conductivity_l=0.02
row plate60 surfaces.0.temperature=60
row plate60_l0.2 surfaces.0.temperature=60 surfaces.0.conductivity_l=0.2
monotonic "l 0.02 -> 0.05 -> 0.2" plate60_l0.02 plate60 plate60_l0.2

echo "### The neighbour rule (base case)"
echo
header
row base
row symmetric model.neighbour_heat_rule=symmetric
echo

echo "### Heat bookkeeping"
echo
echo "From \`OMP_WAIT_POLICY=PASSIVE $heat_tests --gtest_filter='HeatPhysics.*Rule*'\`"
echo "(tests/test_heat_physics.cpp; the CLI does not write Simulation::heat_total()). The drop"
echo "(20 degC, 515 particles) in air at 40 degC, heat_time_scale 500, nothing evaporating"
echo "(evaporation_temperature 1000), 600 steps (about 0.02 s: it lands and warms)."
echo "cool-plate: plate 10 degC, l = 0.3; warm-plate: plate 40 degC, l = 0.05 (the base case"
echo "above). air, solid, between: sums over particles and steps of the temperature increments"
echo "Q_ia, Q_is, Q_ij (Simulation::heat_total(), degC x particles). drift = change of sum t_i -"
echo "(air + solid); bound = the worst-case rounding bound the test derives for it;"
echo "created = between / (|air| + |solid|)."
echo
echo "| rule | case | air | solid | change of sum t_i | between particles | drift | bound | created |"
echo "|---|---|---|---|---|---|---|---|---|"
OMP_WAIT_POLICY=PASSIVE "$heat_tests" --gtest_filter='HeatPhysics.*Rule*' \
  > "$out/bookkeeping.log" 2>&1 || echo "| test failed, see $out/bookkeeping.log |"
awk 'function abs(x) { return x < 0 ? -x : x }
  /^bookkeeping / {
    for (i = 2; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
    created = v["between"] / (abs(v["air"]) + abs(v["solid"]))
    printf "| %s | %s | %.2f | %.2f | %.2f | %.3g | %.3g | %.2g | %.3g %% |\n",
           v["rule"], v["case"], v["air"], v["solid"], v["change"], v["between"], v["drift"], v["bound"],
           100 * created
  }' "$out/bookkeeping.log"
