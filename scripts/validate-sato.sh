#!/usr/bin/env bash
# Sato's contact-angle drag on a slope (docs/validation.md, "Dynamic contact angle (Sato drag)"
# and "Sliding threshold"). A 1 mm drop at dx = 0.2 mm (R/5, 515 particles) starts at rest,
# 4 cm up-slope from the centre of a 10 cm plate, and slides for T_END s (a drop that leaves the
# plate ends the run early: it counts as sliding). Prints Markdown tables:
#   a  hysteresis and speed against k on a 30 degree slope, for the paper's k_r (model.drag_kr,
#      N on every particle that feels tension) and for the contact-line drag
#      (model.drag_contact_line_kr, N/m), plus the static angle on a level plate;
#   b  the sliding threshold: settled speed against the slope angle, contact-line drag, for each
#      k in K_THRESH (default 0.3 and 1 N/m);
#   c  resolution: at dx and at dx / 1.5 (FINE), the contact-line k that just pins at 30 degrees
#      (K_PIN_LINE, 1 N/m) and the paper's k_r (K_PIN_PAPER, 1e-7 N: slides off at dx).
#   f  the contact-line friction (model.drag_contact_line_friction, Pa s), FRICTIONS.
#   g  contact-line pinning (model.drag_pinning, N/m), PINNINGS, from a settled start: gravity
#      ramped up over 0.2 s, a 30 cm plate, the drop 14 cm up-slope, G_END s (default 1.5);
#      then PIN_FINE (default 4e-3 6e-3) at dx / 1.5 with c per length (tension_c_per_length =
#      C / dx) so that the tension per unit length is the same at both spacings.
#   h  the sliding threshold with pinning: the case of g at slopes PIN_ANGLES (default 10 20 30
#      45), pinning PIN_THRESH (default 6e-3 N/m).
# Usage: scripts/validate-sato.sh [a] [b] [c] [f] [g] [h]   (default: a b c)
# env: OUT (run folder), T_END (s), C (tension_c, N), RAMP (tension_threshold_ramp), SPACING,
#      KRS, KLINES (sweeps of a), ANGLES and K_THRESH (b), K_PIN_LINE, K_PIN_PAPER, FINE (c).
# A run whose folder holds a finished run (NAME.done) is not run again: delete OUT to rerun.
# Each run is one thread; OMP_WAIT_POLICY=PASSIVE so that runs beside other work do not spin.
# Needs build/release/cli/droplet (cmake --build build/release --target droplet).
set -euo pipefail
cd "$(dirname "$0")/.."
droplet=${DROPLET:-build/release/cli/droplet}
out=${OUT:-/tmp/droplet-validate/sato}
t_end=${T_END:-0.5}
interval=${INTERVAL:-0.005}
c=${C:-3e-5}
ramp=${RAMP:-15}
spacing=${SPACING:-2.0e-4}
fine=${FINE:-1.333e-4}
radius=1.0e-3
krs=${KRS:-"0 1e-7 1.5e-7 2e-7 3e-7"}
klines=${KLINES:-"0 1e-1 3e-1 1 3"}
frictions=${FRICTIONS:-"0 0.03 0.1 0.3 1 3"}
angles=${ANGLES:-"0 10 20 30 45 60"}
k_threshs=${K_THRESH:-"3e-1 1"}
k_pin_line=${K_PIN_LINE:-1}
k_pin_papers=${K_PIN_PAPER:-1e-7}
pinnings=${PINNINGS:-"0 1e-3 2e-3 3e-3 4e-3 5e-3 6e-3 8e-3 1.2e-2"}
pin_fine=${PIN_FINE-"4e-3 6e-3"}
g_end=${G_END:-1.5}
pin_angles=${PIN_ANGLES:-"10 20 30 45"}
pin_thresh=${PIN_THRESH:-6e-3}
parts=("$@"); [ ${#parts[@]} -eq 0 ] && parts=(a b c)
mkdir -p "$out"

# scene FILE SLOPE_DEG DX: the drop's centre sits radius + dx/2 above the plate along its normal
# (sin a, 0, cos a), 4 cm up-slope from the plate centre along (-cos a, 0, sin a). The domain
# holds the plate at every slope up to 60 degrees (x, z within +-0.05) plus a margin.
scene() {
  local pos
  pos=$(awk -v a="$2" -v r="$radius" -v d="$3" 'BEGIN {
    t = a * atan2(0, -1) / 180; up = 0.04; lift = r + d / 2
    printf "[%.7g, 0, %.7g]", -up * cos(t) + lift * sin(t), up * sin(t) + lift * cos(t) }')
  cat > "$1" <<YAML
name: sato-slope
threads: 1
time: { end: $t_end, output_interval: $interval }
domain: { min: [-0.06, -0.02, -0.06], max: [0.06, 0.02, 0.06] }
fluid: { particle_spacing: $3 }
air: { temperature: 20 }
model: { tension_c: $c, tension_threshold_ramp: $ramp, remove_net_tension: true,
         drag_kr: 0, drag_contact_line_kr: 0, evaporation_temperature: 100 }
collision: { backend: bullet }
drops: [ { radius: $radius, position: $pos, temperature: 20 } ]
surfaces: [ { slope_deg: $2, length: 0.10, width: 0.03, temperature: 20 } ]
stop_when_evaporated: true
YAML
}

# scene_g FILE SLOPE DX: the settled-start case of part g. Gravity grows from 0 over 0.2 s, the
# plate is 30 cm long and the drop starts 14 cm up-slope from its centre (a free drop stays on
# it until about 0.44 s); the domain holds the plate plus 1 cm.
scene_g() {
  local pos
  pos=$(awk -v a="$2" -v r="$radius" -v d="$3" -v l=0.3 'BEGIN {
    t = a * atan2(0, -1) / 180; up = l / 2 - 0.01; lift = r + d / 2
    printf "[%.7g, 0, %.7g]", -up * cos(t) + lift * sin(t), up * sin(t) + lift * cos(t) }')
  cat > "$1" <<YAML
name: sato-slope
threads: 1
time: { end: $g_end, output_interval: $interval }
domain: { min: [-0.16, -0.02, -0.16], max: [0.16, 0.02, 0.16] }
fluid: { particle_spacing: $3, gravity_ramp_time: 0.2 }
air: { temperature: 20 }
model: { tension_c: $c, tension_threshold_ramp: $ramp, remove_net_tension: true,
         drag_kr: 0, drag_contact_line_kr: 0, evaporation_temperature: 100 }
collision: { backend: bullet }
drops: [ { radius: $radius, position: $pos, temperature: 20 } ]
surfaces: [ { slope_deg: $2, length: 0.3, width: 0.03, temperature: 20 } ]
stop_when_evaporated: true
YAML
}

# run NAME SLOPE DX OVERRIDE...: runs once into $out/NAME (a second call reuses the run).
run() {
  local name=$1 slope=$2 dx=$3; shift 3
  local dir="$out/$name" sets=()
  for s in "$@"; do sets+=(--set "$s"); done
  if [ ! -s "$dir/series.csv" ] || [ ! -f "$dir.done" ]; then
    ${SCENE:-scene} "$out/$name.yaml" "$slope" "$dx"
    # ascii frames: stats_g reads drop_label from the frame's text (binary is the default).
    OMP_WAIT_POLICY=PASSIVE "$droplet" run "$out/$name.yaml" -q -o "$dir" --set output.frames=ascii "${sets[@]}" \
      > "$dir.log" 2>&1 || { echo "run $name failed: $(tail -1 "$dir.log")" >&2; return 1; }
    touch "$dir.done"
  fi
}

# awk functions both tables use: the block standard error of x[1..m] in nb blocks, the mean,
# and one decimal ("–" for nan).
awk_stats_lib='
    function blockse(x, m,   b, k, size, bm, bs, bss, cnt, nblk, mean) {
      if (m < 2 * nb) nblk = int(m / 2); else nblk = nb
      if (nblk < 2) return "nan"
      size = m / nblk; bs = 0; bss = 0
      for (b = 0; b < nblk; b++) {
        bm = 0; cnt = 0
        for (k = int(b * size) + 1; k <= int((b + 1) * size); k++) { bm += x[k]; cnt++ }
        bm /= cnt; bs += bm; bss += bm * bm
      }
      mean = bs / nblk
      return sqrt((bss / nblk - mean * mean) * nblk / (nblk - 1) / nblk)
    }
    function avg(x, m,   k, sm) { sm = 0; for (k = 1; k <= m; k++) sm += x[k]; return m ? sm / m : "nan" }
    function f1(x) { return x == "nan" ? "–" : sprintf("%.1f", x) }
'

# stats NAME SLOPE LABEL [MODE]: one table row from $out/NAME/series.csv. The drop is "on the
# plate" from the start until the first frame in which it has no contact particles or less than
# half of its particles are left (a drop that slides off may leave particles stuck behind); the averages are over the frames in the second half of that
# time. Speeds: the centroid's displacement along the down-slope direction (cos a, 0, -sin a)
# over the time. Angles: frames where
# both are defined. Standard errors by block averaging: the frames are cut into NB consecutive
# blocks and s.e. = sd(block means) / sqrt(NB), which holds when blocks are longer than the
# correlation time; "naive" is sd(frames) / sqrt(frames), which takes them as independent.
stats() {
  awk -F, -v a="$2" -v label="$3" -v end="$t_end" -v nb=${NB:-8} -v mode="${4:-a}" "$awk_stats_lib"'
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    {
      n++; t[n] = $col["time"]; cp[n] = $col["contact_particles"]; np[n] = $col["particles"]
      th = a * atan2(0, -1) / 180
      s[n] = $col["centroid_x"] * cos(th) - $col["centroid_z"] * sin(th)
      ad[n] = $col["advancing_deg"]; re[n] = $col["receding_deg"]; st[n] = $col["contact_angle_deg"]
      if (n == 1) n0 = np[1]
      if (cp[n] > 0 && 2 * np[n] > n0 && !gone) last = n; else if (n > 1) gone = 1
    }
    function naivese(x, m,   k, sm, ss) {
      sm = 0; ss = 0; for (k = 1; k <= m; k++) { sm += x[k]; ss += x[k] * x[k] }
      if (m < 2) return "nan"
      sm /= m; return sqrt((ss / m - sm * sm) * m / (m - 1) / m)
    }
    END {
      t_on = t[last]; off = (t_on < end - 1.5 * (t[2] - t[1]))
      m = 0; ns = 0
      for (k = 1; k <= last; k++) {
        if (t[k] < t_on / 2) continue
        if (ad[k] != "nan" && re[k] != "nan") { m++; A[m] = ad[k]; R[m] = re[k]; H[m] = ad[k] - re[k] }
        if (st[k] != "nan") { ns++; S[ns] = st[k] }
      }
      first = 0; q = 0
      for (k = 1; k <= last; k++) { if (!first && t[k] >= t_on / 2) first = k; if (!q && t[k] >= 0.75 * t_on) q = k }
      # Speeds from the centroid displacement along the slope (the sampled velocities alias
      # the oscillations of the drop): second half, third quarter, fourth quarter of the time on the plate.
      ubar = (s[last] - s[first]) / (t[last] - t[first])
      u3 = (s[q] - s[first]) / (t[q] - t[first]); u4 = (s[last] - s[q]) / (t[last] - t[q])
      # By the fourth-quarter speed: pinned below the drag regularisation speed eps = 1 mm/s;
      # slides: left the plate, or faster than 20 mm/s; creeps: in between.
      left_behind = (off && np[n] > 0) ? sprintf(", %d particles left on the plate", np[n]) : ""
      if (off) state = sprintf("slides (left plate at %.2f s%s)", t_on, left_behind)
      else if (u4 > 0.02) state = "slides"
      else if (u4 > 0.001) state = "creeps"
      else state = "pinned"
      if (mode == "a")
        printf "| %s | %s ± %s | %s ± %s | %s ± %s | %s | %.1f | %.1f | %.1f | %.2f | %s |\n", label,
          f1(avg(A, m)), f1(blockse(A, m)), f1(avg(R, m)), f1(blockse(R, m)),
          f1(avg(H, m)), f1(blockse(H, m)), f1(naivese(H, m)), 1e3 * ubar, 1e3 * u3, 1e3 * u4,
          1e3 * (s[last] - s[first]), state
      else if (mode == "level")
        printf "| %s | static %s ± %s (cap fit) | | | | | | | | at rest |\n", label,
          f1(avg(S, ns)), f1(blockse(S, ns))
      else
        printf "| %s | %.1f | %.1f | %.1f | %.2f | %s ± %s | %s ± %s | %s |\n", label,
          1e3 * ubar, 1e3 * u3, 1e3 * u4, 1e3 * (s[last] - s[first]),
          f1(avg(A, m)), f1(blockse(A, m)), f1(avg(R, m)), f1(blockse(R, m)), state
    }' "$out/$1/series.csv"
}

# stats_g NAME SLOPE LABEL DX: one row of table g. On the plate as in stats; the averages are over
# the second half of the time on the plate after gravity reached full strength (0.2 s), i.e.
# from 0.2 + (t_on - 0.2) / 2 to t_on; block s.e. as in stats. Speeds: the centroid's
# displacement along the slope over that window, and over 0.3-0.4 s (the same time for every
# run, while all are on the plate). Drops: in the window's last frame, the drop labels holding
# at least 5% of the particles (frames/*.vtp), and the largest drop's particles (volume / dx^3).
stats_g() {
  local dir="$out/$1" frame
  frame=$(awk -F, -v n0=0 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    { k++; if (k == 1) n0 = $col["particles"]
      if (!gone && ($col["time"] < 0.1 || ($col["contact_particles"] > 0 && 2 * $col["particles"] > n0))) last = k - 1
      else gone = 1 }
    END { printf "%05d", last }' "$dir/series.csv")
  local drops
  drops=$(awk '/Name="drop_label"/ { getline; n = split($0, v, " "); for (i = 1; i <= n; i++) c[v[i]]++
    for (l in c) if (c[l] >= 0.05 * n) d++; print d + 0; exit }' "$dir/frames/frame_$frame.vtp")
  awk -F, -v a="$2" -v label="$3" -v dx="$4" -v drops="$drops" -v nb=${NB:-8} "$awk_stats_lib"'
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    {
      n++; t[n] = $col["time"]; cp[n] = $col["contact_particles"]; np[n] = $col["particles"]
      th = a * atan2(0, -1) / 180
      s[n] = $col["centroid_x"] * cos(th) - $col["centroid_z"] * sin(th)
      ad[n] = $col["advancing_deg"]; re[n] = $col["receding_deg"]; vol[n] = $col["volume"]
      if (n == 1) n0 = np[1]
      if (!gone && (t[n] < 0.1 || (cp[n] > 0 && 2 * np[n] > n0))) last = n; else gone = 1
    }
    function near(T,   k, b) { b = 1; for (k = 1; k <= last; k++) if ((t[k] - T)^2 < (t[b] - T)^2) b = k; return b }
    END {
      t_on = t[last]; w = 0.2 + (t_on - 0.2) / 2; m = 0; first = 0
      for (k = 1; k <= last; k++) {
        if (t[k] < w) continue
        if (!first) first = k
        if (ad[k] != "nan" && re[k] != "nan") { m++; A[m] = ad[k]; R[m] = re[k]; H[m] = ad[k] - re[k] }
      }
      ubar = (s[last] - s[first]) / (t[last] - t[first])
      if (t_on >= 0.4) { p = near(0.3); q = near(0.4); u34 = sprintf("%.0f", 1e3 * (s[q] - s[p]) / (t[q] - t[p])) } else u34 = "–"
      state = (t_on < t[n] || t_on < 0.999 * '"$g_end"') ? sprintf("slides off at %.2f s", t_on) : (ubar > 0.02 ? "slides" : (ubar > 0.001 ? "creeps" : "pinned"))
      printf "| %s | %s ± %s | %s ± %s | %s ± %s | %s | %.1f | %s | %s (%d of %d) | %.2f–%.2f s, %d frames | %s |\n", label,
        f1(avg(A, m)), f1(blockse(A, m)), f1(avg(R, m)), f1(blockse(R, m)),
        f1(avg(H, m)), f1(blockse(H, m)), m, 1e3 * ubar, u34, drops, vol[last] / (dx * dx * dx) + 0.5, np[last],
        w, t_on, m, state
    }' "$dir/series.csv"
}

header_a() {
  echo "| $1 | advancing (deg) | receding (deg) | hysteresis (deg) | naive s.e. of hysteresis | speed, 2nd half (mm/s) | 3rd quarter (mm/s) | 4th quarter (mm/s) | distance, 2nd half (mm) | state |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
}
header_b() {
  echo "| $1 | speed, 2nd half (mm/s) | 3rd quarter (mm/s) | 4th quarter, settled (mm/s) | distance, 2nd half (mm) | advancing (deg) | receding (deg) | state |"
  echo "|---|---|---|---|---|---|---|---|"
}

echo "Scene: \`$out/<run>.yaml\` as written by this script; c = $c N, tension_threshold_ramp = $ramp,"
echo "remove_net_tension, dx = $spacing m, T_END = $t_end s, frames every $interval s; angles and"
echo "speeds averaged over the second half of the time the drop is on the plate; ± is the block s.e."
echo "(${NB:-8} blocks); speeds from the centroid's displacement along the slope. Part g runs for G_END = $g_end s and"
echo "averages over its own window (docs/validation.md, part g)."
echo

for part in "${parts[@]}"; do
  case $part in
  g)
    echo "### g. 30 degree slope, contact-line pinning (model.drag_pinning, N/m), settled start"
    echo
    echo "| pinning (N/m) | advancing (deg) | receding (deg) | hysteresis (deg) | frames | speed, window (mm/s) | speed, 0.3–0.4 s (mm/s) | drops (largest of particles) | window | state |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
    for k in $pinnings; do
      SCENE=scene_g run "pin_$k" 30 "$spacing" "model.drag_pinning=$k" && stats_g "pin_$k" 30 "$k, dx $spacing" "$spacing"
    done
    cpl=$(awk -v c="$c" -v d="$spacing" 'BEGIN { printf "%.6g", c / d }')
    for k in $pin_fine; do
      SCENE=scene_g run "fine_pin_$k" 30 "$fine" "model.drag_pinning=$k" "model.tension_c_per_length=$cpl" &&
        stats_g "fine_pin_$k" 30 "$k, dx $fine, c = $cpl N/m × dx" "$fine"
    done
    echo
    ;;
  h)
    echo "### h. Slope angle sweep, contact-line pinning $pin_thresh N/m, settled start"
    echo
    echo "| slope (deg) | advancing (deg) | receding (deg) | hysteresis (deg) | frames | speed, window (mm/s) | speed, 0.3–0.4 s (mm/s) | drops (largest of particles) | window | state |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
    for a in $pin_angles; do
      if [ "$a" = 30 ]; then name="pin_$pin_thresh"; else name="slope${a}_pin_$pin_thresh"; fi
      SCENE=scene_g run "$name" "$a" "$spacing" "model.drag_pinning=$pin_thresh" && stats_g "$name" "$a" "$a" "$spacing"
    done
    echo
    ;;
  f)
    echo "### f. 30 degree slope, contact-line friction (model.drag_contact_line_friction, Pa s)"
    echo
    header_a "friction (Pa s)"
    for k in $frictions; do
      if [ "$k" = 0 ]; then run kr_0 30 "$spacing" model.drag_kr=0 && stats kr_0 30 0
      else run "fr_$k" 30 "$spacing" "model.drag_contact_line_friction=$k" && stats "fr_$k" 30 "$k"; fi
    done
    echo
    ;;
  a)
    echo "### a. 30 degree slope, paper's k_r (model.drag_kr, N)"
    echo
    header_a "k_r (N)"
    run level 0 "$spacing" && stats level 0 "level plate, no drag" level
    for k in $krs; do run "kr_$k" 30 "$spacing" "model.drag_kr=$k" && stats "kr_$k" 30 "$k"; done
    echo
    echo "### a. 30 degree slope, contact-line drag (model.drag_contact_line_kr, N/m)"
    echo
    header_a "k_line (N/m)"
    for k in $klines; do
      if [ "$k" = 0 ]; then run kr_0 30 "$spacing" model.drag_kr=0 && stats kr_0 30 0
      else run "kl_$k" 30 "$spacing" "model.drag_contact_line_kr=$k" && stats "kl_$k" 30 "$k"; fi
    done
    echo
    ;;
  b)
    for k_thresh in $k_threshs; do
      echo "### b. Slope angle sweep, contact-line k = $k_thresh N/m"
      echo
      header_b "slope (deg)"
      for a in $angles; do
        if [ "$a" = 30 ]; then name="kl_$k_thresh"; else name="slope${a}_kl_$k_thresh"; fi
        run "$name" "$a" "$spacing" "model.drag_contact_line_kr=$k_thresh" && stats "$name" "$a" "$a" b
      done
      echo
    done
    ;;
  c)
    echo "### c. Resolution, 30 degree slope: the same k at dx = $spacing and $fine m"
    echo
    header_b "drag, dx (m)"
    for dx in "$spacing" "$fine"; do
      pre=""; [ "$dx" = "$spacing" ] || pre="fine_"
      run "${pre}kl_$k_pin_line" 30 "$dx" "model.drag_contact_line_kr=$k_pin_line" &&
        stats "${pre}kl_$k_pin_line" 30 "contact line $k_pin_line N/m, dx $dx" b
      for kp in $k_pin_papers; do
        run "${pre}kr_$kp" 30 "$dx" "model.drag_kr=$kp" && stats "${pre}kr_$kp" 30 "paper k_r $kp N, dx $dx" b
      done
    done
    echo
    ;;
  esac
done
