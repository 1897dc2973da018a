#!/usr/bin/env bash
# Makes the README's pictures from the public-domain NASA astronaut portrait of Debian's
# python3-skimage (fetched by scripts/setup.sh into build/demo-data/): the decomposition
# (input, normals, albedo, shading, matte, confidence) and every style on a sphere and on the face.
#
#   scripts/make_pictures.sh [FACERELIGHT] [OUTDIR]
# Defaults: build/bin/facerelight, docs/pictures. Needs oiiotool and the DejaVu font.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
fr=${1:-$here/build/bin/facerelight}
out=${2:-$here/docs/pictures}
me=make_pictures.sh
. "$here/scripts/pictures_common.sh"

"$fr" "$src" --decompose -o "$tmp/face.exr"
oiiotool "$src" --cut $crop -o "$tmp/in.png"
oiiotool "$tmp/face.exr" --ch N.X,N.Y,N.Z --mulc 0.5 --addc 0.5 --cut $crop -d uint8 -o "$tmp/n.png"
oiiotool "$tmp/face.exr" --ch albedo.R,albedo.G,albedo.B --colorconvert linear sRGB --cut $crop -d uint8 -o "$tmp/a.png"
oiiotool "$tmp/face.exr" --ch shading.R,shading.G,shading.B --mulc 0.5 --colorconvert linear sRGB --cut $crop -d uint8 -o "$tmp/s.png"
oiiotool "$tmp/face.exr" --ch mask.A,mask.A,mask.A --cut $crop -d uint8 -o "$tmp/m.png"
oiiotool "$tmp/face.exr" --ch confidence.Y,confidence.Y,confidence.Y --cut $crop -d uint8 -o "$tmp/c.png"
for p in in:input n:normals a:albedo s:shading m:matte c:confidence; do
  label "$tmp/${p%%:*}.png" "$tmp/L${p%%:*}.png" "${p#*:}"
done
oiiotool "$tmp/Lin.png" "$tmp/Ln.png" "$tmp/La.png" "$tmp/Ls.png" "$tmp/Lm.png" "$tmp/Lc.png" \
  --mosaic:pad=4 6x1 -d uint8 -o "$out/decomposition.png"

styles=$("$fr" --styles | awk '{print $1}')
spheres=() faces=() args=()
for s in $styles; do
  args+=("$tmp/face.exr" --relight "$s" -o "$tmp/r_$s.png")
done
"$fr" "${args[@]}"
for s in $styles; do
  "$fr" --sphere:size=136 "$s" -o "$tmp/sph_$s.png"
  label "$tmp/sph_$s.png" "$tmp/Lsph_$s.png" "$s"
  oiiotool "$tmp/r_$s.png" --cut $crop -o "$tmp/f_$s.png"
  label "$tmp/f_$s.png" "$tmp/Lf_$s.png" "$s"
  spheres+=("$tmp/Lsph_$s.png")
  faces+=("$tmp/Lf_$s.png")
done
n=${#spheres[@]}
oiiotool "${spheres[@]}" --mosaic:pad=4 ${n}x1 -d uint8 -o "$out/styles_spheres.png"
oiiotool "$tmp/Lin.png" "${faces[@]}" --mosaic:pad=4 $((n + 1))x1 -d uint8 -o "$out/styles_face.png"
echo "make_pictures.sh: wrote $out/decomposition.png, styles_spheres.png, styles_face.png"
