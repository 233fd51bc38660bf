#!/usr/bin/env bash
# Mode-2 oscillation of a free drop with model.tension_form: physical against Rayleigh's
# f = (1/2 pi) sqrt(8 gamma / (rho R^3)): a 1 mm sphere of water (gamma = 0.072 N/m, no gravity,
# no solid) seeded on the lattice and given the l = 2 potential flow so that its surface first
# moves out by 5 % of R, run T_END s (0.03, about 3.6 periods); the frequency from the zero
# crossings of <z^2> - (<x^2> + <y^2>)/2 (build/release/tools/rayleigh_mode2, one run per
# spacing, one thread). Prints a Markdown table (docs/validation.md, "Mode-2 oscillation").
# About 1 min at R/dx = 6, 5 at 9, 20 at 13 on a loaded core.
set -euo pipefail
cd "$(dirname "$0")/.."
tool=${RAYLEIGH:-build/release/tools/rayleigh_mode2}
spacings=${SPACINGS:-"6 9 13"}
t_end=${T_END:-0.03}
echo "| R/dx | particles | half periods | f (Hz) | Rayleigh (Hz) | f / Rayleigh | D, 2nd half period / last (m²) |"
echo "|---|---|---|---|---|---|---|"
for ratio in $spacings; do
  OMP_WAIT_POLICY=PASSIVE "$tool" --ratio "$ratio" --end "$t_end" --threads 1 |
    awk '{ printf "| %s | %s | %d | %.1f | %.1f | %.3f | %.2g / %.2g |\n", $1, $2, ($3 > 0 ? $3 - 1 : 0), $4, $5, $6, $7, $8 }'
done
