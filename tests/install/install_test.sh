#!/usr/bin/env bash
# Builds examples/consumer and examples/exposure_plugin against the INSTALLED package and runs
# them through the installed host. Also checks the link contracts of DESIGN §2 with ldd.
#   install_test.sh PREFIX SOURCE_DIR WORK_DIR
# Exit 77 (ctest: skipped) when the package is not installed, unless FACERELIGHT_REQUIRE_SHARED=1.
set -euo pipefail
prefix=$1 src=$2 work=$3
config=$(find "$prefix" -path '*cmake/facerelight/facerelightConfig.cmake' 2>/dev/null | head -1)
if [ -z "$config" ]; then
  echo "install_test: facerelight is not installed in $prefix (run scripts/setup.sh)"
  [ "${FACERELIGHT_REQUIRE_SHARED:-0}" = 1 ] && exit 1
  exit 77
fi
rm -rf "$work" && mkdir -p "$work"
export OPENIMAGEIO_DEBUG=0
fail() { echo "install_test: FAIL: $*"; exit 1; }

# 1. An outside project links both libraries with find_package(facerelight CONFIG) alone: no
#    OCIO/OIIO/dlib CMake files are consulted (their config dirs are hidden from the search).
cmake -S "$src/examples/consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenColorIO=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_dlib=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenImageIO=ON >/dev/null \
  || fail "configuring examples/consumer against $prefix"
cmake --build "$work/consumer" >/dev/null || fail "building examples/consumer"
"$work/consumer/consumer" | tee "$work/consumer.txt"
grep -q "shading of channel R" "$work/consumer.txt" || fail "consumer output"

# 2. The example plugin builds out of tree and the installed host loads it.
cmake -S "$src/examples/exposure_plugin" -B "$work/plugin" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" >/dev/null \
  || fail "configuring examples/exposure_plugin"
cmake --build "$work/plugin" >/dev/null || fail "building examples/exposure_plugin"
host="$prefix/bin/facerelight"
FACERELIGHT_PLUGIN_PATH="$work/plugin" "$host" --plugins | tee "$work/plugins.txt"
grep -q -- "--exposure" "$work/plugins.txt" || fail "installed host did not load the example plugin"
oiiotool --pattern constant:color=0.25,0.25,0.25 16x16 3 -d float -o "$work/grey.exr"
FACERELIGHT_PLUGIN_PATH="$work/plugin" "$host" "$work/grey.exr" --exposure 1 -o "$work/bright.exr"
v=$(oiiotool "$work/bright.exr" --printstats | awk '/Stats Avg/ {print $3}')
[ "$v" = "0.500000" ] || fail "--exposure 1 gave $v, expected 0.5"

# 3. Link contracts: core never links dlib; every plugin except decompose neither.
core=$(find "$prefix" -name 'libfacerelight_core.so' | head -1)
[ -n "$core" ] || fail "libfacerelight_core.so not installed"
! ldd "$core" | grep -q dlib || fail "libfacerelight_core links dlib"
for p in "$prefix"/lib*/facerelight/plugins/*.so; do
  case "$(basename "$p")" in *decompose*) continue ;; esac
  ! ldd "$p" | grep -q dlib || fail "$(basename "$p") links dlib"
done
echo "install_test: OK"
