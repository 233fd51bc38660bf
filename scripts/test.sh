#!/usr/bin/env bash
# README command 2: install what is missing, check the C++ layout against .clang-format
# (scripts/check-format.sh), build, run the whole test suite and a sweep through a local Slurm
# (scripts/test-slurm.sh), then check that the tests still kill a handful of mutants of the
# paper's thresholds (docs/testing.md; a few minutes: the engine's tests rebuilt in /tmp once,
# then one file per mutant), and run the fast tests again under AddressSanitizer and
# UndefinedBehaviourSanitizer (scripts/test-sanitizers.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/check-format.sh
scripts/build.sh
ctest --preset release -j2
scripts/test-slurm.sh  # a 2x2 droplet sweep through a one-node Slurm started for it
scripts/mutate.sh --ci
scripts/test-sanitizers.sh
