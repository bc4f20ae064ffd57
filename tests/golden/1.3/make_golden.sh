#!/usr/bin/env bash
# Writes the format 1.3 golden files (8 and 16-bit images whose stripes use the lattice path's
# linear predictor, payload version 2: docs/image-codec.md) and their expected decodes from the
# sources in tests/test_image_file.cpp (golden13_sources). Run from a build folder's parent:
#   bash tests/golden/1.3/make_golden.sh build
# Existing golden files must not change: rewrite them only with a new minor version.
set -eu
build=${1:-build}
UVC_WRITE_GOLDEN=1 "$build/tests/test_image_file" --gtest_filter='ImageFileGolden13.*'
ls -l "$(dirname "$0")"
