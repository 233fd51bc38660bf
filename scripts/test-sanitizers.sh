#!/usr/bin/env bash
# The fast tests again under AddressSanitizer and UndefinedBehaviourSanitizer (the debug preset,
# build/debug): the unit tests of every module that run in seconds, plus the end-to-end guard
# and output tests (the bad inputs of issue 18 and full-disk runs, through the real executable).
# Left out: the tests that run whole simulations for seconds of simulated time (test_simulation,
# *_physics, test_cli, test_cli_render, calibration, test_cli_resume), which under the
# sanitizers' -O0 would take most of the CI's half hour; the release pass runs them.
# Also left out: test_collision's brute-force agreement sweeps (thousands of probes through both
# backends; their code paths are run by the smaller collision tests kept here).
# The debug preset leaves the Python module out (DROPLET_BUILD_PYTHON OFF, CMakePresets.json): a
# sanitized module loads only into a Python started with the sanitizer runtime preloaded.
# Called by scripts/test.sh (.ci/run) after the release suite.
set -euo pipefail
cd "$(dirname "$0")/.."

tests=(test_kernel test_neighbour_grid test_sph test_hirayama_heat test_abe_tension test_cohesion
       test_sato_drag test_measure test_scene test_frame_io test_mesh_io test_collision
       test_output_folder test_checkpoint test_cli_guards test_cli_output)

cmake --preset debug >/dev/null
cmake --build --preset debug --target droplet "${tests[@]}"
export OMP_NUM_THREADS=2 OMP_WAIT_POLICY=PASSIVE
# Every report is an error; leaks too (LeakSanitizer, part of ASan).
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Per program: a gtest filter, and ASan options beyond the common ones.
declare -A filter=(
  [test_collision]="-CollisionBackends.FclAndBulletAgreeOnProbes:CollisionBackends.FclAndBulletFindTheSameCandidates:*ProbeNearHasTheBitsOfTheProbe*:*MatchesSphereWithinFacetError*:CollisionSphere.SignAtVerticesAndEdges"
)
# ChildProcess.ACrashIsReportedWithItsSignal raises SIGSEGV in a child on purpose: ASan's own
# handler would turn it into exit 1 instead of the signal the test expects.
declare -A asan_extra=([test_mesh_io]=":handle_segv=0")
failed=()
for t in "${tests[@]}"; do
  start=$(date +%s)
  if ! ASAN_OPTIONS="$ASAN_OPTIONS${asan_extra[$t]:-}" \
       build/debug/tests/"$t" --gtest_brief=1 --gtest_filter="${filter[$t]:-*}" \
       >build/debug/"$t".log 2>&1; then
    failed+=("$t")
    tail -40 build/debug/"$t".log
  fi
  echo "sanitizers: $t $(( $(date +%s) - start )) s"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "sanitizers: FAILED: ${failed[*]} (logs in build/debug/*.log)"
  exit 1
fi
echo "sanitizers: all ${#tests[@]} test programs pass under ASan + UBSan"
