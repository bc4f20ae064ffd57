#!/usr/bin/env bash
# Writes the tiled-image golden files (format 1.2, SPEC.md section 25) and their expected decodes
# from the sources in tests/test_image_tiles.cpp (golden_sources). Run from a build folder's parent:
#   bash tests/golden/1.2/make_golden.sh build
# Existing golden files must not change: rewrite them only with a new minor version.
set -eu
build=${1:-build}
UVC_WRITE_GOLDEN=1 "$build/tests/test_image_tiles" --gtest_filter='ImageTilesGolden.*'
ls -l "$(dirname "$0")"
