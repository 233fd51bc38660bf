#!/usr/bin/env bash
# The wall's viscous stress (fluid.wall_slip, docs/model.md section 2) against Stokes' first
# problem: a slab of liquid (nu = 1e-4 m^2/s, no gravity, no tension, viscosity_alpha 0) on a
# level plate set moving at U = 0.01 m/s along it; at t = 0.01 s (boundary layer
# delta = 2 sqrt(nu t) = 2 mm) the momentum its centre has lost per unit area and its velocity
# profile against the closed forms (tools/stokes_first.h), for no slip and Navier slip lengths
# 0.2 and 1 mm, at dx = 0.4, 0.28, 0.2, 0.14 mm (delta / dx = 5 to 14), with the wall's density
# share fluid.wall_density continuum (the default) and layered. One run each, one thread
# (build/release/tools/stokes_first). Prints a Markdown table (docs/validation.md, "The wall's
# viscous stress"). About 8 min of CPU, most of it at 0.14 mm.
set -euo pipefail
cd "$(dirname "$0")/.."
tool=${STOKES:-build/release/tools/stokes_first}
spacings=${SPACINGS:-"4e-4 2.8e-4 2e-4 1.4e-4"}
threads=${THREADS:-1}
densities=${DENSITIES:-"continuum layered"}
echo "| wall_density | wall | b (mm) | dx (mm) | δ/dx | particles | loss / closed form | whole slab | profile rms, max (U) | lowest layer (dx) | effective slip (mm) | closed form at it |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for density in $densities; do
  for case in "no_slip 0" "navier 2e-4" "navier 1e-3"; do
    set -- $case
    for dx in $spacings; do
      OMP_WAIT_POLICY=PASSIVE "$tool" --dx "$dx" --slip "$1" --slip-length "$2" --threads "$threads" \
        --wall-density "$density" |
        awk -v wall="$1" -v b="$2" -v density="$density" '{ printf "| %s | %s | %g | %.2f | %.1f | %d | %.3f | %.3f | %.4f, %.4f | %.3f | %.4f | %.3f |\n",
          density, wall, b * 1e3, $1 * 1e3, 2e-3 / $1, $2, $7, $8, $9, $10, $11 / $1, $12 * 1e3, $13 }'
    done
  done
done
