#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz (clang, ASan + UBSan) in a build folder of their
# own and runs each of them for a while on its seed corpus. Exit status 0 only if no harness
# found a crash, a leak, undefined behaviour, a timeout or an out-of-memory input.
#
#   scripts/fuzz.sh [--seconds N] [--build-dir DIR] [--jobs N] [--only NAME] [--no-apt]
#
# Defaults: 45 s per harness, one job, build folder ./build-fuzz. Measured on 2 shared cores:
# `--seconds 60` takes ~4.6 min for the four harnesses once built (plus the build: ~40 small
# files with clang, not the dlib-heavy pipeline). CI short run: `scripts/fuzz.sh --seconds 20`. A long
# run, e.g. one hour per harness on two cores, keeping the corpora for the next run:
#
#   scripts/fuzz.sh --seconds 3600 --jobs 2
#
# Corpora grow in DIR/corpus/NAME (seeds are generated at build time into
# DIR/tests/fuzz/seeds, never copied from ../shared). A failing input is written to
# DIR/findings/NAME/crash-… (or timeout-…, oom-…, leak-…): reproduce with `DIR/bin/NAME FILE`,
# fix the reader, and keep the file in tests/fuzz/regressions/NAME/ under a name that says what
# it breaks — ctest replays that folder in every build (tests/fuzz/replay).
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build-fuzz"
seconds=45
jobs=1
only=""
apt=1
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --no-apt) apt=0; shift ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    *) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

# clang and libFuzzer's runtime (Debian: clang, libclang-rt-14-dev) next to the project's packages.
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  if [ "$apt" = 1 ] && [ "$(id -u)" = 0 ]; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev >/dev/null
  else
    echo "fuzz.sh: needs clang and libFuzzer: apt-get install clang libclang-rt-14-dev" >&2
    exit 1
  fi
fi

export OPENIMAGEIO_DEBUG=0
CC=clang CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DFACERELIGHT_FUZZ=ON -DFACERELIGHT_SANITIZE=ON -DFACERELIGHT_BUILD_TESTS=OFF \
  -DFACERELIGHT_BUILD_BENCH=OFF -DFACERELIGHT_BUILD_EXAMPLES=OFF >/dev/null
ninja -C "$build" -j"${FACERELIGHT_JOBS:-2}" fuzzers

# Leaks in third-party frames (OIIO's plugin registry, OpenEXR's thread pool) are theirs: see
# tests/sanitizers/lsan.supp, which names only third-party libraries.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:${ASAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$here/tests/sanitizers/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

status=0
seeds="$build/tests/fuzz/seeds"
for name in fuzz_face_model fuzz_aov_exr fuzz_scene_json fuzz_pts; do
  [ -n "$only" ] && [ "$only" != "$name" ] && continue
  case "$name" in
    fuzz_face_model) seed="$seeds/face_model" ;;
    fuzz_aov_exr) seed="$seeds/aov_exr" ;;
    fuzz_scene_json) seed="$seeds/scene_json $here/styles" ;;
    fuzz_pts) seed="$seeds/pts" ;;
  esac
  corpus="$build/corpus/$name"
  findings="$build/findings/$name"
  mkdir -p "$corpus" "$findings"
  echo "fuzz.sh: $name for ${seconds}s"
  start=$(date +%s)
  # With -jobs, libFuzzer forks workers that log to ./fuzz-N.log: run them in the findings
  # folder. One job runs in this process (no fork, its log is log.txt).
  parallel=()
  [ "$jobs" -gt 1 ] && parallel=(-jobs="$jobs" -workers="$jobs")
  # shellcheck disable=SC2086
  if ! (cd "$findings" && "$build/bin/$name" "$corpus" $seed -max_total_time="$seconds" \
      "${parallel[@]}" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=20 -max_len=65536 \
      -artifact_prefix="$findings/" -print_final_stats=1 >"$findings/log.txt" 2>&1); then
    echo "fuzz.sh: $name FAILED; see $findings/log.txt" >&2
    tail -n 40 "$findings/log.txt" >&2
    status=1
  fi
  end=$(date +%s)
  runs=$(cat "$findings"/log.txt "$findings"/fuzz-*.log 2>/dev/null |
    awk '/stat::number_of_executed_units:/ {s += $2} END {print s + 0}' || true)
  echo "fuzz.sh: $name done in $((end - start)) s, $runs executions, corpus $(ls "$corpus" | wc -l) files"
done
exit $status
