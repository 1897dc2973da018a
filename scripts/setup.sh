#!/usr/bin/env bash
# Sets up facerelight on Debian 12: installs the Debian packages it needs, configures, builds and
# installs it, and fetches the demo portrait. Idempotent: a second run only rebuilds what changed.
#
#   scripts/setup.sh [--prefix DIR] [--build-dir DIR] [--no-apt] [--debug] [--test-tools]
#
# Defaults: prefix /usr/local when run as root, else ~/.local; build folder ./build.
# --test-tools also installs what the tests use beyond the build: a real Slurm (slurm-wlm,
# munge) for the farm test, clang with its fuzzer and sanitizer runtimes, heaptrack.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
prefix=""
build="$here/build"
apt=1
build_type=Release
test_tools=0
while [ $# -gt 0 ]; do
  case "$1" in
    --prefix) prefix=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --no-apt) apt=0; shift ;;
    --debug) build_type=Debug; shift ;;
    --test-tools) test_tools=1; shift ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [ -z "$prefix" ]; then
  if [ "$(id -u)" = 0 ]; then prefix=/usr/local; else prefix="$HOME/.local"; fi
fi

# Debian packages (shared/docs/ENVIRONMENT.md). libblas-dev/liblapack-dev are needed by dlib's
# CMake config; libdlib-data ships the 68-point landmark model.
packages=(cmake g++ ninja-build pkg-config
  libopenimageio-dev openimageio-tools libopencolorio-dev opencolorio-tools
  libopenexr-dev openexr libimath-dev libeigen3-dev
  libdlib-dev libdlib-data libblas-dev liblapack-dev
  libopencv-dev libgtest-dev libbenchmark-dev nlohmann-json3-dev
  python3-openimageio python3-numpy gnuplot-nox hyperfine fonts-dejavu-core)
if [ "$test_tools" = 1 ]; then
  packages+=(slurm-wlm munge clang libclang-rt-14-dev heaptrack)
fi
if [ "$apt" = 1 ]; then
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" != 0 ]; then
      echo "setup.sh: missing Debian packages: ${missing[*]}" >&2
      echo "setup.sh: run as root, or: sudo apt-get install -y --no-install-recommends ${missing[*]}" >&2
      exit 1
    fi
    echo "setup.sh: installing ${#missing[@]} Debian packages"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
fi

# The demo portrait: the public-domain NASA astronaut photo from Debian's python3-skimage data
# (only that file is extracted; the package is not installed).
demo_dir="$build/demo-data"
if [ ! -s "$demo_dir/astronaut.png" ]; then
  mkdir -p "$demo_dir"
  tmp=$(mktemp -d)
  if (cd "$tmp" && apt-get download -qq python3-skimage >/dev/null 2>&1); then
    dpkg-deb --fsys-tarfile "$tmp"/python3-skimage_*.deb \
      | tar -x -C "$tmp" --wildcards '*/skimage/data/astronaut.png'
    cp "$(find "$tmp" -name astronaut.png | head -1)" "$demo_dir/astronaut.png"
  elif [ -f /usr/lib/python3/dist-packages/skimage/data/astronaut.png ]; then
    cp /usr/lib/python3/dist-packages/skimage/data/astronaut.png "$demo_dir/astronaut.png"
  else
    echo "setup.sh: warning: could not fetch the demo portrait (python3-skimage)" >&2
  fi
  rm -rf "$tmp"
fi

echo "setup.sh: building in $build, installing to $prefix"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" \
  -DCMAKE_INSTALL_PREFIX="$prefix" >/dev/null
cmake --build "$build" -j "${FACERELIGHT_JOBS:-$(nproc)}"
cmake --install "$build" >/dev/null

# The Surrey Face Model is not ours to ship (non-commercial licence): it is found at run time.
# If a copy sits beside the source tree (../shared/models/sfm), install it for the installed tool.
sfm_src="$here/../shared/models/sfm"
sfm_dst="$prefix/share/facerelight/models/sfm"
if [ -f "$sfm_src/sfm_shape_3448.bin" ] && [ ! -f "$sfm_dst/sfm_shape_3448.bin" ]; then
  mkdir -p "$sfm_dst"
  cp "$sfm_src"/*.bin "$sfm_src"/*.txt "$sfm_src"/*.json "$sfm_dst"/
fi
if [ ! -f "$sfm_dst/sfm_shape_3448.bin" ] && [ -z "${FACERELIGHT_MODEL_DIR:-}" ] && [ ! -f "$sfm_src/sfm_shape_3448.bin" ]; then
  echo "setup.sh: note: no Surrey Face Model found. Get share/ from https://github.com/patrikhuber/eos" >&2
  echo "setup.sh:       (non-commercial licence) and pass --model-dir or set FACERELIGHT_MODEL_DIR." >&2
fi
echo "setup.sh: done: $prefix/bin/facerelight"
