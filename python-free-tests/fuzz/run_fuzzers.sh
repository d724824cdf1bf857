#!/usr/bin/env bash
# Fuzzes every libFuzzer target of a TEXGRAPH_FUZZ build for a bounded time each, starting
# from the same seeds as the replay tests (CMakeLists.txt here). New inputs go to a scratch
# corpus, never into the repository. Exits non-zero on the first crash, leak, sanitizer
# report, timeout or out-of-memory; the failing input is kept in the artifacts folder and
# belongs in corpus/NAME/ once fixed (as a regression input). The scratch corpora and the
# targets' temporary files (TMPDIR) live in one folder that is removed on any exit, and so is
# the artifacts folder the script made itself unless a target failed.
# libFuzzer's random seed is FUZZ_SEED if set, else derived from the checkout's commit, so a
# rerun on the same commit starts with the same mutations, while every new commit explores
# new ones. The runs agree for the first several thousand inputs and then drift apart (the
# targets' threads and timing change what coverage feedback sees), so this makes a rerun
# likelier to repeat a result, not certain to. FUZZ_SEED=0 asks libFuzzer for a random seed.
# Usage: python-free-tests/fuzz/run_fuzzers.sh BUILD_DIR [SECONDS_PER_TARGET] [ARTIFACTS_DIR]
set -euo pipefail
build=${1:?usage: run_fuzzers.sh BUILD_DIR [SECONDS] [ARTIFACTS_DIR]}
seconds=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
own_artifacts=0
if [ -n "${3:-}" ]; then
  artifacts=$3
else
  artifacts=$(mktemp -d /tmp/texgraph-fuzz-artifacts.XXXXXX)
  own_artifacts=1
fi
mkdir -p "$artifacts"
tmp=$(mktemp -d /tmp/texgraph-fuzz-tmp.XXXXXX)
found=0
cleanup() {
  rm -rf "$tmp"
  if [ "$own_artifacts" = 1 ] && [ "$found" = 0 ]; then rm -rf "$artifacts"; fi
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
data=$root/python-free-tests/data
if [ -z "${FUZZ_SEED:-}" ]; then
  commit=$(git -C "$root" rev-parse HEAD 2>/dev/null || echo 0)
  # The commit's first 8 hex digits, as a number in [1, 2^31).
  FUZZ_SEED=$(((16#${commit:0:8} % 2147483647) + 1))
  [ "$commit" = 0 ] && FUZZ_SEED=0
fi
echo "fuzz: seed $FUZZ_SEED (FUZZ_SEED=$FUZZ_SEED repeats this run)"

declare -A seeds=(
  [graph]="$here/corpus/graph $root/samples $data/good $data/bad"
  [atlas_sidecar]="$here/corpus/atlas_sidecar"
  [volume_vdb]="$here/corpus/volume_vdb $data/volume"
  [image_file]="$here/corpus/image_file $data/images"
  [scene]="$here/corpus/scene $root/samples/scenes $data/bad_scene"
  [obj_file]="$here/corpus/obj_file $data/raster"
)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=suppressions=$root/python-free-tests/lsan.supp
export TMPDIR=$tmp

for name in graph atlas_sidecar volume_vdb image_file scene obj_file; do
  scratch=$tmp/corpus-$name
  mkdir "$scratch"
  echo "fuzz: $name for ${seconds}s"
  # shellcheck disable=SC2086  # the seed folders are separate arguments
  "$build/python-free-tests/fuzz/fuzz_$name" "$scratch" ${seeds[$name]} \
    -seed="$FUZZ_SEED" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -artifact_prefix="$artifacts/$name-" -print_final_stats=1 2>"$artifacts/$name.log" || {
    found=1
    tail -n 60 "$artifacts/$name.log"
    echo "fuzz: $name FAILED; the input is in $artifacts/" >&2
    exit 1
  }
  grep -E "^stat::number_of_executed_units|^stat::new_units_added" "$artifacts/$name.log" | sed "s/^/fuzz: $name /"
  rm -rf "$scratch"
done
echo "fuzz: all targets ran ${seconds}s without a finding"
