#!/usr/bin/env bash
# Checks --decompose:refine=1 on every portrait of ../shared/data/faces (docs/refine.md, issue 9):
# decomposes each one without and with refinement (with its .pts landmarks where present; the
# voc_* files are 0-based), the refined one with --threads 1 and 2; runs the shared contract
# check (aovcheck.py) on the refined AOV and scripts/refine_artefacts.py (bounded change, no
# spikes at the matte edge, consistent Z, no NaN, bit-identical across threads).
# A photo in which no face is found (not decomposable) is listed and skipped.
#
#   scripts/refine_check.sh [FACERELIGHT] [FACES_DIR]
# Exit 1 if any decomposable portrait fails.
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
fr=${1:-$here/build/bin/facerelight}
faces=${2:-$here/../shared/data/faces}
check=${AOVCHECK:-$faces/../../tools/contract/aovcheck.py}
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export OPENIMAGEIO_DEBUG=0
bad=0 ok=0 skipped=0
run() {  # run NAME IN OPTS PTSARGS
  local name=$1 in=$2 opts=$3 pts=$4
  if ! "$fr" -q --threads 2 "$in" --decompose$opts -o "$tmp/$name.fit.exr" >"$tmp/$name.log" 2>&1; then
    echo "SKIP $name: not decomposable ($(tail -1 "$tmp/$name.log"))"
    skipped=$((skipped + 1))
    return
  fi
  "$fr" -q --threads 1 "$in" --decompose$opts:refine=1 -o "$tmp/$name.t1.exr" &&
    "$fr" -q --threads 2 "$in" --decompose$opts:refine=1 -o "$tmp/$name.t2.exr" || {
    echo "FAIL $name: refine=1 failed"
    bad=$((bad + 1))
    return
  }
  local c a
  c=$($py "$check" "$tmp/$name.t2.exr" $pts)
  local rc=$?
  a=$($py "$here/scripts/refine_artefacts.py" "$tmp/$name.fit.exr" "$tmp/$name.t2.exr" "$tmp/$name.t1.exr")
  local ra=$?
  if [ $rc -ne 0 ] || [ $ra -ne 0 ]; then bad=$((bad + 1)); else ok=$((ok + 1)); fi
  echo "$name: contract: $c | artefacts: $a"
}
for img in "$faces"/*.jpg "$faces"/*.png "$faces"/*.gif; do
  [ -f "$img" ] || continue
  base=$(basename "${img%.*}")
  ptss=("$faces/$base".pts "$faces/${base}"_face*.pts)
  found=0
  for p in "${ptss[@]}"; do
    [ -f "$p" ] || continue
    found=1
    b=0
    [[ $(basename "$p") == voc_* ]] && b=0 || b=1
    run "$(basename "${p%.pts}")" "$img" ":landmarks=$p:landmarks-base=$b" "--pts $p --pts-base $b"
  done
  [ $found -eq 1 ] || run "$base" "$img" "" ""
done
echo "refine_check.sh: $ok passed, $bad failed, $skipped not decomposable"
[ $bad -eq 0 ]
