#!/usr/bin/env bash
# The measures at the contact line (engine/measure.h: footprint_radius, line_angle_deg,
# line_advancing_deg, line_receding_deg) on synthetic lattice drops of known shape: spherical
# caps of 30-150 degrees and caps sheared by x += tan(15 deg) z on a 30 degree slope, and
# sessile drops of Young-Laplace (tools/young_laplace.h) at Bond numbers 0.1-3, each cut from a
# cubic lattice at three random placements and jittered by up to 0.15 dx, at R0/dx = 6, 9, 13,
# 18 and 26 (R0 the radius of the sphere of the drop's volume; LINE_R0=9,13 for some). Prints the
# Markdown table of docs/validation.md: per case the mean and the largest error (measured minus
# known) over the placements, in degrees and in percent of the footprint radius. The test
# executable makes it (MeasureLine.DISABLED_ErrorTable); about 5 minutes on one core.
set -euo pipefail
cd "$(dirname "$0")/.."
test_measure=build/release/tests/test_measure
[ -x "$test_measure" ] || { echo "build first: cmake --build build/release --target test_measure" >&2; exit 1; }
OMP_WAIT_POLICY=PASSIVE OMP_NUM_THREADS=1 "$test_measure" --gtest_also_run_disabled_tests \
  --gtest_filter='MeasureLine.DISABLED_ErrorTable' | grep '^|'
