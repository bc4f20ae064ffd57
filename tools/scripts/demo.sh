#!/usr/bin/env bash
# The main job on a generated sample: build, make 10 million uniform ray directions, compress them
# (oct, 16 bits, 13 window bits), restore them and print the angular error.
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${UVC_BUILD:-$root/build}
n=${UVC_DEMO_COUNT:-10000000}
bash "$root/tools/scripts/deps.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target uvc_tool uvc_datagen
out=$build/demo
mkdir -p "$out"
"$build/data-gen/uvc-datagen" uniform --count "$n" --seed 1 -o "$out/rays.f32"
"$build/tools/uvc/uvc" encode "$out/rays.f32" -o "$out/rays.uvc" --quantizer oct --bits 16 --window-bits 13 --permutation "$out/rays.perm"
"$build/tools/uvc/uvc" decode "$out/rays.uvc" -o "$out/back.f32"
"$build/tools/uvc/uvc" stat "$out/rays.uvc" --reference "$out/rays.f32" --permutation "$out/rays.perm" --check
