#!/usr/bin/env bash
# Writes the format 1.4 golden files (8 and 16-bit images whose stripes are token stripes, payload
# version 3: docs/image-codec.md, "Token stripes") and their expected decodes from the sources in
# tests/test_image_file.cpp (golden14_sources). Run from a build folder's parent:
#   bash tests/golden/1.4/make_golden.sh build
# Existing golden files must not change: rewrite them only with a new minor version.
set -eu
build=${1:-build}
UVC_WRITE_GOLDEN=1 "$build/tests/test_image_file" --gtest_filter='ImageFileGolden14.*'
ls -l "$(dirname "$0")"
