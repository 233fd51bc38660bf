#!/usr/bin/env bash
# The measures at the contact line (footprint_radius, line_angle_deg, line_advancing_deg,
# line_receding_deg) beside the cap fit's (contact_angle_deg, base_radius, advancing_deg,
# receding_deg) on two scenes as they ship: the built-in default slope (the paper's sliding
# drop) and scenes/sessile.yaml (level plate, c calibrated for 90 degrees). Three runs each, the
# drop started 0, 0.1 and 0.2 dx higher (the runs are deterministic; this is what makes them
# differ), one thread, T_END s each (default: 1.0 s for sessile, 0.6 s for the slope, whose
# mesh contact makes a step dearer). Per run, the mean and sd over the frames of the second
# half (and line_fit_rms in dx, and how many frames have a line angle at all); then the mean
# over the runs with the spread of the run means (max - min). SCENES picks
# (default "sessile default"). Prints the Markdown tables of docs/validation.md. About 2 minutes
# (sessile) and 10 minutes (slope) per run on one free core.
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=build/release/cli/droplet
[ -x "$droplet" ] || { echo "build first: cmake --build build/release --target droplet" >&2; exit 1; }
out=${OUT:-/tmp/droplet-validate/line-scenes}
mkdir -p "$out"
dx=3.3e-4

summarise() {  # series.csv, t_end -> one line: per column mean sd (second half of the run)
  awk -F, -v t_end="$2" -v dx="$dx" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    $col["time"] >= t_end / 2 {
      split("contact_angle_deg line_angle_deg advancing_deg line_advancing_deg receding_deg line_receding_deg base_radius footprint_radius wetted_area height line_fit_rms", names, " ")
      frames++
      for (k = 1; k <= 11; k++) {
        v = $col[names[k]]
        if (v == "nan") { bad[k]++; continue }
        if (names[k] == "wetted_area") v = sqrt(v / 3.14159265358979)
        if (k >= 7 && k <= 10) v *= 1e3  # mm
        if (k == 11) v /= dx  # in spacings
        n[k]++; s[k] += v; ss[k] += v * v
      }
    }
    END {
      for (k = 1; k <= 11; k++) {
        m = n[k] ? s[k] / n[k] : 0; var = n[k] ? ss[k] / n[k] - m * m : 0
        printf "%s %.4g %.3g ", (n[k] ? "ok" : "nan"), m, sqrt(var > 0 ? var : 0)
      }
      printf "%d %d\n", n[2], frames
    }' "$1"
}

header="| run | cap angle | line angle | cap adv. | line adv. | cap rec. | line rec. | base_radius (mm) | footprint_radius (mm) | √(wetted_area/π) (mm) | height (mm) | line_fit_rms (dx) | frames with a line angle |"
rule="|---|---|---|---|---|---|---|---|---|---|---|---|---|"

for scene in ${SCENES:-sessile default}; do
  case $scene in
    default) file=""; z0=0.009375; x0=-0.011908; t_end=${T_END:-0.6} ;;
    sessile) file=scenes/sessile.yaml; z0=2.165e-3; x0=0.0; t_end=${T_END:-1.0} ;;
    *) echo "unknown scene $scene (sessile, default)" >&2; exit 1 ;;
  esac
  echo
  echo "$scene (${file:-built-in default}), T_END = $t_end s, mean ± sd over t >= $(awk -v t="$t_end" 'BEGIN{print t/2}') s:"
  echo
  echo "$header"
  echo "$rule"
  rows=()
  for lift in 0 0.1 0.2; do
    dir="$out/$scene-lift$lift"
    z=$(awk -v z="$z0" -v l="$lift" -v dx="$dx" 'BEGIN { printf "%.6g", z + l * dx }')
    # shellcheck disable=SC2086
    OMP_WAIT_POLICY=PASSIVE "$droplet" run $file -q --overwrite -o "$dir" --set threads=1 \
      --set time.end="$t_end" --set "drops.0.position=[$x0,0,$z]" > "$dir.log" 2>&1 ||
      { echo "| +$lift dx | run failed: $(tail -1 "$dir.log") |"; continue; }
    line=$(summarise "$dir/series.csv" "$t_end")
    rows+=("$line")
    echo "$line" | awk -v name="+$lift dx" '{
      printf "| %s |", name
      for (k = 0; k < 11; k++) {
        if ($(3 * k + 1) == "nan") { printf " nan |"; continue }
        if (k < 6) printf " %.1f ± %.1f |", $(3 * k + 2), $(3 * k + 3)
        else printf " %.2f ± %.2f |", $(3 * k + 2), $(3 * k + 3)
      }
      printf " %d of %d |\n", $34, $35 }'
  done
  printf '%s\n' "${rows[@]}" | awk '{
      got += $34; all += $35
      for (k = 0; k < 11; k++) {
        v = $(3 * k + 2)
        if ($(3 * k + 1) == "nan") { nanrun[k]++; continue }
        n[k]++; s[k] += v
        if (!(k in lo) || v < lo[k]) lo[k] = v
        if (!(k in hi) || v > hi[k]) hi[k] = v
      } }
    END {
      printf "| mean of %d runs (spread) |", NR
      for (k = 0; k < 11; k++) {
        if (!n[k]) { printf " nan |"; continue }
        if (k < 6) printf " %.1f (%.1f) |", s[k] / n[k], hi[k] - lo[k]
        else printf " %.2f (%.2f) |", s[k] / n[k], hi[k] - lo[k]
      }
      printf " %d of %d |\n", got, all }'
done
