#!/usr/bin/env bash
# The farm test (issue 7, DESIGN §6 --farm): a 6-frame decomposition through a REAL single-node
# Slurm on loopback (../shared/tools/slurm-local), no mock scheduler.
#
#   tests/farm/farm_test.sh BUILD_OR_INSTALL_DIR      (the folder with bin/facerelight)
#
# 1. `--farm:chunk=2 slurm --frames 1-6 in.#.png --decompose -o out.#.exr` writes all 6 frames
#    (3 array tasks) and exits 0, one "frame N ok" line per frame;
# 2. with frame 4 broken (not an image) the job exits non-zero, names frame 4, and the other 5
#    frames are written (a task attempts every frame of its chunk);
# 3. frame 4 repaired, the same command with --skip-existing exits 0 and writes only frame 4
#    (the other outputs keep their inodes: outputs are replaced by rename, so a rewrite would
#    show).
# The cluster runs in a private folder on free ports (other Slurm users on the machine are not
# touched) and is stopped on exit, whatever happens. Needs `apt-get install -y slurm-wlm munge`.
# Without sbatch the test is skipped (exit 0, a SKIP line) unless FACERELIGHT_REQUIRE_SHARED is
# set, then it fails. Exit status: 0 pass or skip, 1 failure.
set -uo pipefail

T0=$(date +%s.%N)
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
shared=${FACERELIGHT_SHARED_DIR:-$src/../shared}

say() { echo "farm_test: $*"; }
fail() { say "FAIL: $*"; exit 1; }
skip() {
  if [ -n "${FACERELIGHT_REQUIRE_SHARED:-}" ]; then fail "$* (FACERELIGHT_REQUIRE_SHARED is set)"; fi
  say "SKIP: $*"
  exit 0
}

[ $# -eq 1 ] || { echo "usage: $0 BUILD_OR_INSTALL_DIR" >&2; exit 2; }
host=$(cd "$1" 2>/dev/null && pwd)/bin/facerelight
[ -x "$host" ] || fail "$1/bin/facerelight is not an executable"
command -v sbatch >/dev/null || skip "sbatch not found (apt-get install -y slurm-wlm munge)"
[ "$(id -u)" = 0 ] || skip "slurm-local starts munge and slurmd: run as root"
for b in squeue scontrol munged slurmctld slurmd; do
  command -v "$b" >/dev/null || fail "$b not found (apt-get install -y slurm-wlm munge)"
done
photo=$shared/data/faces/skimage_astronaut.png
start=$shared/tools/slurm-local/start.sh
[ -f "$photo" ] && [ -f "$start" ] || skip "$shared (test photo and tools/slurm-local) not found"

work=$(mktemp -d "${TMPDIR:-/tmp}/facerelight-farm-test.XXXXXX")
export SLURMLOCAL_BASE=$work/slurm
cleanup() {
  bash "$shared/tools/slurm-local/stop.sh" >"$work/stop.log" 2>&1 || cat "$work/stop.log"
  if [ "${keep:-0}" = 1 ]; then say "kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
keep=1  # until the end: a failure leaves the logs for inspection

# Two free TCP ports for slurmctld and slurmd (the defaults may be taken by another cluster).
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
ports=()
for p in $(shuf -i 20000-29999 -n 50); do
  port_free "$p" && port_free "$((p + 1))" && { ports=("$p" "$((p + 1))"); break; }
done
[ ${#ports[@]} -eq 2 ] || fail "no free pair of TCP ports on 127.0.0.1"
export SLURMLOCAL_CTLD_PORT=${ports[0]} SLURMLOCAL_SLURMD_PORT=${ports[1]}
bash "$start" >"$work/start.log" 2>&1 || { cat "$work/start.log"; fail "slurm-local/start.sh failed"; }
# shellcheck disable=SC1091
source "$SLURMLOCAL_BASE/env.sh"
say "$(tail -1 "$work/start.log")"

cd "$work" || fail "cannot enter $work"
frame() { printf '%s.%04d.%s' "$1" "$2" "$3"; }
for f in 1 2 3 4 5 6; do ln -s "$photo" "$(frame in "$f" png)"; done
export OPENIMAGEIO_DEBUG=0

# run NAME ARGS...: the farm command line, stdout/stderr into NAME.out/NAME.err, status in $status
run() {
  local name=$1; shift
  local t=$(date +%s.%N)
  "$host" --farm:chunk=2 slurm "$@" >"$name.out" 2>"$name.err"
  status=$?
  say "$name: exit $status in $(awk -v a="$t" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s"
}
expect_line() {  # FILE REGEX WHAT
  grep -Eq "$2" "$1" || { cat "$1"; fail "$3"; }
}
inode() { stat -c %i "$1"; }

# 1. All six frames through Slurm.
run all --frames 1-6 in.#.png --decompose -o out.#.exr
[ "$status" = 0 ] || { cat all.out all.err; fail "the 6-frame farm job exited $status"; }
for f in 1 2 3 4 5 6; do
  expect_line all.out "^frame $f ok\$" "no 'frame $f ok' line"
  "$host" "$(frame out "$f" exr)" --info >info.txt 2>&1 || { cat info.txt; fail "$(frame out "$f" exr) is not a decomposition"; }
  grep -q "facerelight:sh\|SH" info.txt || { cat info.txt; fail "$(frame out "$f" exr) has no SH"; }
done
expect_line all.err "submitted Slurm job [0-9]+: 6 frames in 3 tasks" "not submitted as 3 tasks"

# 2. Frame 4 broken: reported, the job fails, the other five are written.
rm in.0004.png
echo "this is not an image" >in.0004.png
run broken --frames 1-6 in.#.png --decompose -o b.#.exr
[ "$status" != 0 ] || { cat broken.out broken.err; fail "the job with a broken frame 4 exited 0"; }
expect_line broken.out "^frame 4 failed: .+" "frame 4 is not reported as failed"
[ "$(grep -c ' failed' broken.out)" = 1 ] || { cat broken.out; fail "frames other than 4 failed"; }
[ ! -e b.0004.exr ] || fail "b.0004.exr was written from a broken input"
for f in 1 2 3 5 6; do
  expect_line broken.out "^frame $f ok\$" "frame $f not ok with frame 4 broken"
  [ -s "$(frame b "$f" exr)" ] || fail "$(frame b "$f" exr) not written with frame 4 broken"
done
expect_line broken.err "error: 1 of 6 frames failed" "no one-line summary of the failure"
say "broken frame reported as: $(grep '^frame 4' broken.out)"

# 3. Repaired, resumed with --skip-existing: only frame 4 is decomposed again.
rm in.0004.png
ln -s "$photo" in.0004.png
declare -A before
for f in 1 2 3 5 6; do before[$f]=$(inode "$(frame b "$f" exr)"); done
run resume --skip-existing --frames 1-6 in.#.png --decompose -o b.#.exr
[ "$status" = 0 ] || { cat resume.out resume.err; fail "the resumed job exited $status"; }
for f in 1 2 3 4 5 6; do expect_line resume.out "^frame $f ok\$" "frame $f not ok after resuming"; done
[ -s b.0004.exr ] || fail "frame 4 not written by the resumed job"
for f in 1 2 3 5 6; do
  [ "${before[$f]}" = "$(inode "$(frame b "$f" exr)")" ] || fail "frame $f was rewritten by --skip-existing"
done
job_dir=$(ls -td .facerelight-farm/job-* | head -1)
[ "$(cat "$job_dir"/task-*.log | grep -c 'ok (exists)')" = 5 ] || {
  cat "$job_dir"/task-*.log; fail "the resumed tasks did not skip the 5 existing frames"; }

keep=0
say "PASS in $(awk -v a="$T0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s (cluster start and stop included)"
