#!/usr/bin/env bash
# Where the layer on the floor sits in water at rest (fluid.wall_density, docs/model.md section
# 2): a tank 8 mm wide (a floor and four side walls), water 3 mm deep, gravity, no tension,
# alpha 0.2, 0.1 s from the lattice (build/release/tools/wall_tank), at dx = 0.4, 0.28, 0.2 mm,
# with wall_density continuum and layered, each with wall_pressure consistent (the physical
# form's) and mirror (the default). One run each, one thread. Of the centre's columns (within
# 2 mm of the axis): the share of their weight the floor's pressure term carries (the contacts,
# which hold a particle at dx/2, the rest), the lowest layer's height and the gaps above it, its
# density, and its excess over the bulk's hydrostatic profile (a line fitted to layers 2-6, read
# at its height). Prints a Markdown table (docs/validation.md, "The layer on the wall"). About
# 10 min of CPU, most of it at 0.2 mm.
set -euo pipefail
cd "$(dirname "$0")/.."
tool=${TANK:-build/release/tools/wall_tank}
spacings=${SPACINGS:-"4e-4 2.8e-4 2e-4"}
pressures=${PRESSURES:-"consistent mirror"}
echo "| wall_pressure | wall_density | dx (mm) | particles | mean speed (mm/s) | weight on the wall term | lowest layer (dx) | gap 1–2 (dx) | gap 2–3 (dx) | ρ1 / ρ0 | ρ1 − hydrostatic (kg/m³) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for pressure in $pressures; do
  for density in continuum layered; do
    for dx in $spacings; do
      OMP_WAIT_POLICY=PASSIVE "$tool" --dx "$dx" --width 8e-3 --depth 3e-3 --end 0.1 \
        --wall-density "$density" --wall-pressure "$pressure" --threads 1 |
        awk -v pressure="$pressure" -v density="$density" '{ dx = $1
          printf "| %s | %s | %.2f | %d | %.2f | %.3f | %.3f | %.3f | %.3f | %.5f | %+.2f |\n",
            pressure, density, dx * 1e3, $2, $4 * 1e3, $5, $6 / dx, ($7 - $6) / dx, ($8 - $7) / dx,
            $10 / 1000, $10 - $14 }'
    done
  done
done
