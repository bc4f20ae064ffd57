#!/usr/bin/env bash
# cmake --install exports uvc::uvc for find_package(uvc): the README's example builds against it.
# A build with the converters also exports uvc::convert: a pipeline example reads and writes a PNG
# and a PLY through it, loading the modules installed beside the library (not the build tree's).
set -eu
build=${UVC_BUILD_DIR:?set UVC_BUILD_DIR}
src=${UVC_SOURCE_DIR:?set UVC_SOURCE_DIR}
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
cmake --install "$build" --prefix "$d/prefix" --component Unspecified >/dev/null
# the package names targets and paths relative to itself, never a path of the machine that built it
pkg=$(ls -d "$d"/prefix/lib*/cmake/uvc)
if grep -nE '(^|[";( ])/[A-Za-z]' "$pkg"/*.cmake; then echo "absolute paths in the installed package (above)"; exit 1; fi
# a sanitized libuvc needs its consumer built with the same runtime
flags=""
grep -q "^UVC_SANITIZE:BOOL=ON" "$build/CMakeCache.txt" && flags="-fsanitize=address,undefined"
# and with the same compiler: a static libuvc carries its compiler's OpenMP runtime (libgomp, libomp)
cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt")
convert=OFF
grep -q "^UVC_BUILD_TOOLS:BOOL=ON" "$build/CMakeCache.txt" && convert=ON
cmake -S "$src/tests/install" -B "$d/build" -G Ninja -DCMAKE_PREFIX_PATH="$d/prefix" -DUVC_CONSUMER_CONVERT=$convert -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
  >"$d/cfg.log" 2>&1 || { cat "$d/cfg.log"; exit 1; }
cmake --build "$d/build" >"$d/build.log" 2>&1 || { cat "$d/build.log"; exit 1; }
out=$("$d/build/example")
echo "$out"
# the first vector, (0, 0, 1), comes back within the oct16 bound (0.96 degrees: z > 0.9998)
echo "$out" | awk '/^3 vectors in [0-9]+ bytes; first decoded:/ { ok = ($NF > 0.9998) } END { exit ok ? 0 : 1 }' || { echo "unexpected output"; exit 1; }
[ "$convert" = ON ] || exit 0
mkdir "$d/work"
# the installed package moved elsewhere: the library still finds its modules beside itself
libdir=$(basename "$(dirname "$(dirname "$pkg")")")
mv "$d/prefix" "$d/moved"
out=$(env -u UVC_MODULE_DIR LD_LIBRARY_PATH="$d/moved/$libdir" "$d/build/convert_example" "$d/work") || { echo "$out"; echo "convert_example failed"; exit 1; }
echo "$out"
echo "$out" | grep -q "^image: 31x17 uint16, 526 of 527 pixels with a normal" || { echo "unexpected image line"; exit 1; }
echo "$out" | grep -q "^cloud: 50 points from an ascii PLY, 7 columns back" || { echo "unexpected cloud line"; exit 1; }
echo "$out" | grep -qF "($d/moved/$libdir/uvc/uvc_images.so)" && echo "$out" | grep -qF "($d/moved/$libdir/uvc/uvc_clouds.so)" \
  || { echo "the modules did not come from the installed package"; exit 1; }
head -c 12 "$d/work/cloud.ply" | grep -q "^ply" && sed -n 2p "$d/work/cloud.ply" | grep -q "^format ascii 1.0" || { echo "cloud.ply is not the ascii PLY asked for"; exit 1; }
