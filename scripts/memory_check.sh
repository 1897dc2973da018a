#!/usr/bin/env bash
# Issue 6, item 5: decomposing and relighting a long sequence in ONE process keeps memory flat.
# Runs the built host on N frames (symlinks to one annotated photo of ../shared, so every frame
# does the full work: read, landmarks from .pts, fit, albedo/SH, relight, write) and reads the
# resident size (VmRSS) that `-v` prints after every frame. Prints the figures at frame 10 and
# at the last frame and their ratio; exit status 1 if the last is more than 5% above frame 10.
#
#   scripts/memory_check.sh [--build-dir DIR] [--frames N] [--threads N] [--photo IMG --pts PTS]
#                           [--style NAME] [--keep]
#
# Defaults: ./build, 100 frames, --threads 2, ../shared/data/faces/lfpw_image_0001.png (412 x 600)
# with its .pts, style rembrandt. The frames' outputs go to a temporary folder, removed at the
# end unless --keep.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build"
frames=100
threads=2
photo="$here/../shared/data/faces/lfpw_image_0001.png"
pts="$here/../shared/data/faces/lfpw_image_0001.pts"
style=rembrandt
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --photo) photo=$2; shift 2 ;;
    --pts) pts=$2; shift 2 ;;
    --style) style=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "memory_check.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ "$frames" -ge 10 ] || { echo "memory_check.sh: --frames must be at least 10" >&2; exit 2; }
host="$build/bin/facerelight"
[ -x "$host" ] || { echo "memory_check.sh: no host at $host (build first)" >&2; exit 2; }
for f in "$photo" "$pts"; do
  [ -f "$f" ] || { echo "memory_check.sh: no such file: $f" >&2; exit 2; }
done

work=$(mktemp -d "${TMPDIR:-/tmp}/facerelight-memory.XXXXXX")
[ "$keep" = 1 ] || trap 'rm -rf "$work"' EXIT
ext="${photo##*.}"
for ((i = 1; i <= frames; ++i)); do
  n=$(printf '%04d' "$i")
  ln -s "$(realpath "$photo")" "$work/in.$n.$ext"
  ln -s "$(realpath "$pts")" "$work/in.$n.pts"
done

export OPENIMAGEIO_DEBUG=0
start=$(date +%s)
"$host" --threads "$threads" --frames "1-$frames" -v "$work/in.#.$ext" \
  "--decompose:landmarks=$work/in.#.pts" -o "$work/aov.#.exr" --relight "$style" \
  -o "$work/lit.#.exr" >"$work/stdout.txt" 2>"$work/log.txt" || {
  echo "memory_check.sh: the host failed; its log:" >&2
  tail -n 20 "$work/log.txt" >&2
  exit 1
}
end=$(date +%s)

# "facerelight: frame K/N (F)  … rss X MB": K counts frames done.
rss_at() {
  awk -v k="$1" '$1 == "facerelight:" && $2 == "frame" { split($3, a, "/");
    if (a[1] == k) for (i = 4; i < NF; ++i) if ($i == "rss") print $(i + 1) }' "$work/log.txt"
}
r10=$(rss_at 10)
rlast=$(rss_at "$frames")
if [ -z "$r10" ] || [ -z "$rlast" ]; then
  echo "memory_check.sh: no rss figures in the host's log ($work/log.txt)" >&2
  exit 1
fi
awk -v a="$r10" -v b="$rlast" -v n="$frames" -v s="$((end - start))" 'BEGIN {
  r = b / a;
  printf "memory_check: rss at frame 10: %.1f MB, at frame %d: %.1f MB, ratio %.4f (%d s)\n",
         a, n, b, r, s;
  exit (r > 1.05) }' || { echo "memory_check.sh: resident size grew by more than 5%" >&2; exit 1; }
