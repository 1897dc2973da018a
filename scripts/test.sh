#!/usr/bin/env bash
# Sets up facerelight (scripts/setup.sh, same options) and runs the whole test suite with ctest:
# unit tests, end-to-end CLI tests, the contract checks of ../shared/tools/contract, and the
# out-of-tree example built against the installed package. Exit status 0 only if all pass.
#
#   scripts/test.sh [--prefix DIR] [--build-dir DIR] [--no-apt]
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build"
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  [ "${args[$i]}" = --build-dir ] && build=${args[$((i + 1))]}
done

"$here/scripts/setup.sh" --test-tools "$@"

# With ../shared beside the tree (always in CI), data tests must run, not skip.
if [ -d "$here/../shared" ]; then export FACERELIGHT_REQUIRE_SHARED=1; fi
export OPENIMAGEIO_DEBUG=0
# Suites run side by side (FACERELIGHT_JOBS, default the core count); the farm test, which owns the
# local Slurm, runs alone (RUN_SERIAL).
ctest --test-dir "$build" --output-on-failure --timeout 1500 -j "${FACERELIGHT_JOBS:-$(nproc)}"
