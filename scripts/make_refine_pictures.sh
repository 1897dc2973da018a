#!/usr/bin/env bash
# Makes docs/pictures/refine_*.png (docs/refine.md) from the public-domain NASA astronaut portrait
# of Debian's python3-skimage (found as scripts/make_pictures.sh finds it): the fitted and the
# refined normal map (--decompose vs --decompose:refine=1), and both relit with the same style.
#
#   scripts/make_refine_pictures.sh [FACERELIGHT] [OUTDIR] [STYLE]
# Defaults: build/bin/facerelight, docs/pictures, rembrandt. Needs oiiotool and the DejaVu font.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
fr=${1:-$here/build/bin/facerelight}
out=${2:-$here/docs/pictures}
style=${3:-rembrandt}
me=make_refine_pictures.sh
. "$here/scripts/pictures_common.sh"

"$fr" "$src" --decompose -o "$tmp/fit.exr"
"$fr" "$src" --decompose:refine=1 -o "$tmp/ref.exr"
"$fr" "$tmp/fit.exr" --relight "$style" -o "$tmp/fit_r.png" "$tmp/ref.exr" --relight "$style" -o "$tmp/ref_r.png"
oiiotool "$src" --cut $crop -o "$tmp/in.png"
for k in fit ref; do
  oiiotool "$tmp/$k.exr" --ch N.X,N.Y,N.Z --mulc 0.5 --addc 0.5 --cut $crop -d uint8 -o "$tmp/${k}_n.png"
  oiiotool "$tmp/${k}_r.png" --cut $crop -o "$tmp/${k}_rc.png"
done
# The change of the normals, amplified 4x around mid-grey.
oiiotool "$tmp/ref.exr" --ch N.X,N.Y,N.Z "$tmp/fit.exr" --ch N.X,N.Y,N.Z --sub --mulc 2 --addc 0.5 \
  --cut $crop -d uint8 -o "$tmp/d.png"
label "$tmp/in.png" "$tmp/Lin.png" "input"
label "$tmp/fit_n.png" "$tmp/Lfn.png" "fitted N"
label "$tmp/ref_n.png" "$tmp/Lrn.png" "refined N"
label "$tmp/d.png" "$tmp/Ld.png" "change x4"
label "$tmp/fit_rc.png" "$tmp/Lfr.png" "$style, fitted"
label "$tmp/ref_rc.png" "$tmp/Lrr.png" "refined"
oiiotool "$tmp/Lin.png" "$tmp/Lfn.png" "$tmp/Lrn.png" "$tmp/Ld.png" --mosaic:pad=4 4x1 -d uint8 \
  -o "$out/refine_normals.png"
oiiotool "$tmp/Lin.png" "$tmp/Lfr.png" "$tmp/Lrr.png" --mosaic:pad=4 3x1 -d uint8 \
  -o "$out/refine_relit.png"
echo "make_refine_pictures.sh: wrote $out/refine_normals.png, refine_relit.png"
