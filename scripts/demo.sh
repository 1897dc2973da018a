#!/usr/bin/env bash
# The main job on a built-in default: sets up facerelight (scripts/setup.sh, same options), then
# decomposes the public-domain astronaut portrait from Debian's python3-skimage into an AOV EXR and
# relights it in several portrait styles. Results go to ./out/ (PNG previews and EXRs).
#
#   scripts/demo.sh [--prefix DIR] [--build-dir DIR] [--no-apt] [-- IMAGE]
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build"
prefix=""
image=""
setup_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --) image=${2:-}; break ;;
    --build-dir) build=$2; setup_args+=("$1" "$2"); shift 2 ;;
    --prefix) prefix=$2; setup_args+=("$1" "$2"); shift 2 ;;
    *) setup_args+=("$1"); shift ;;
  esac
done
[ -n "$prefix" ] || { if [ "$(id -u)" = 0 ]; then prefix=/usr/local; else prefix="$HOME/.local"; fi; }

"$here/scripts/setup.sh" "${setup_args[@]}"

fr="$prefix/bin/facerelight"
[ -n "$image" ] || image="$build/demo-data/astronaut.png"
out="$here/out"
mkdir -p "$out"
name=$(basename "${image%.*}")
echo "demo: decomposing $image"
"$fr" -v "$image" --decompose -o "$out/$name.exr"
"$fr" "$out/$name.exr" --info
for style in rembrandt loop butterfly split rim clamshell under broad short; do
  "$fr" "$out/$name.exr" --relight "$style" -o "$out/$name.$style.exr" -o "$out/$name.$style.png"
done
echo "demo: wrote $out/$name.exr and $out/$name.<style>.png for 9 styles"
