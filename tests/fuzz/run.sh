#!/usr/bin/env bash
# Builds the reader fuzz harnesses with clang and runs each for a bounded time over its seed
# corpus (fuzz_readers: scenario, sweep and override text; fuzz_mesh: Gmsh .msh files). Usage: tests/fuzz/run.sh [SECONDS (60)] [BUILD_DIR (build-fuzz)] [cmake -D options...]
# Exit status: 0 when nothing was found, non-zero with libFuzzer's report (and the crashing
# input, written as BUILD_DIR/crash-*) otherwise.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}
build_dir=${2:-build-fuzz}
shift 2 || shift $# || true
cxx=${CXX_FUZZ:-$(command -v clang++-14 || command -v clang++)}
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  CXX=$cxx cmake -S tests/fuzz -B "$build_dir" "${generator[@]}" "$@"
elif [ $# -gt 0 ]; then
  cmake -S tests/fuzz -B "$build_dir" "$@"
fi
cmake --build "$build_dir" -j "$(nproc)"

seeds="$build_dir/seeds"
corpus="$build_dir/corpus"  # what the fuzzer adds; kept between runs by hand, fresh in CI
rm -rf "$seeds"
python3 tests/fuzz/make_seeds.py "$seeds"
mkdir -p "$corpus"
# The seeds hold the issue's 140 KB and 200 KB cases, so inputs may be that long. Each input
# must be read within 10 s and in 2 GiB (the harness's lattices are kept under 64 MiB).
# detect_leaks=0: nlohmann's and the readers' allocations are freed at exit anyway; leaks are
# not what this looks for, and LeakSanitizer does not run under every CI container's ptrace.
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  "$build_dir/fuzz_readers" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=300000 -artifact_prefix="$build_dir/" -print_final_stats=1 "$corpus" "$seeds"

# The mesh reader, as long again: seeded with the Gmsh files of the tests and the shipped
# example (ASCII, binary, parametric, cut short). Inputs up to 300 KB, as above.
mesh_seeds="$build_dir/mesh_seeds"
mesh_corpus="$build_dir/mesh_corpus"
rm -rf "$mesh_seeds"
mkdir -p "$mesh_seeds" "$mesh_corpus"
cp tests/sw/meshes/*.msh scenarios/*.msh "$mesh_seeds/"
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  "$build_dir/fuzz_mesh" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=300000 -artifact_prefix="$build_dir/mesh-" -print_final_stats=1 "$mesh_corpus" \
  "$mesh_seeds"
