#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/, the fuzz preset: clang, ASan + UBSan) and runs each for
# SECONDS (default 60), one after the other, one job each, on a copy of the committed seed
# corpus (fuzz/corpus/NAME; new inputs go to build/fuzz/corpus/NAME, not into the repository).
# A crash, leak, sanitizer report or timeout stops that fuzzer and leaves its input in
# build/fuzz/findings/NAME/; turn it into a regression test (tests/test_scene.cpp,
# test_frame_io.cpp, test_mesh_io.cpp) and add it to fuzz/corpus/NAME.
#   scripts/fuzz.sh [SECONDS] [scene|frame|mesh ...]
#   scripts/fuzz.sh --seeds    # remake fuzz/corpus/mesh from meshes/ (the importer's messages)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang++-14 >/dev/null || { echo "fuzz.sh: needs clang++-14 and libclang-rt-14-dev (apt-get install clang-14 libclang-rt-14-dev)"; exit 1; }
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz >/dev/null

if [ "${1:-}" = "--seeds" ]; then
  rm -f fuzz/corpus/mesh/*.msg
  build/fuzz/fuzz/make_mesh_seeds fuzz/corpus/mesh meshes/tilted_plate.obj meshes/two_materials.obj \
    meshes/level_plate.stl meshes/bowl.ply tests/data/triangle.3mf
  ls -l fuzz/corpus/mesh
  exit 0
fi

seconds=${1:-60}
shift || true
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(scene frame mesh)
status=0
for name in "${names[@]}"; do
  corpus=build/fuzz/corpus/$name findings=build/fuzz/findings/$name
  mkdir -p "$corpus" "$findings"
  cp -n fuzz/corpus/"$name"/* "$corpus"/ 2>/dev/null || true
  echo "fuzz.sh: fuzz_$name for $seconds s"
  # -timeout: an input that takes 10 s is a hang; -rss_limit_mb: one that takes 2 GB a leak.
  if ! build/fuzz/fuzz/fuzz_"$name" "$corpus" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -max_len=65536 -jobs=1 -workers=1 -print_final_stats=1 \
      -artifact_prefix="$findings"/ >build/fuzz/fuzz_"$name".log 2>&1; then
    echo "fuzz.sh: fuzz_$name FOUND something: $(ls "$findings")"; status=1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb|cov:" build/fuzz/fuzz_"$name".log | tail -3
done
exit $status
