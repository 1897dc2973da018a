# Shared by scripts/make_pictures.sh and scripts/make_refine_pictures.sh (sourced, not run):
# finds the astronaut portrait, sets up a temporary folder and the label helper.
# Expects: here (the source tree), out (the output folder), me (the calling script's name).
src=$here/build/demo-data/astronaut.png
[ -f "$src" ] || src=/usr/lib/python3/dist-packages/skimage/data/astronaut.png
[ -f "$src" ] || { echo "$me: no astronaut.png (run scripts/setup.sh)" >&2; exit 1; }
font=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
export OPENIMAGEIO_DEBUG=0

label() {  # label IN OUT TEXT
  oiiotool "$1" --text:x=6:y=18:size=15:font=$font:color=1,1,1:shadow=1 "$3" -o "$2"
}
crop=136x170+156+48  # the astronaut's face (her matte's box, grown)
