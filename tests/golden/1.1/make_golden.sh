#!/usr/bin/env bash
# Writes the image-layout golden files (format 1.1, SPEC.md section 23) and their expected decodes
# from the sources in tests/test_image_file.cpp (golden_sources). Run from a build folder's parent:
#   bash tests/golden/1.1/make_golden.sh build
# Existing golden files must not change: rewrite them only with a new minor version.
set -eu
build=${1:-build}
UVC_WRITE_GOLDEN=1 "$build/tests/test_image_file" --gtest_filter='ImageFileGolden.*'
ls -l "$(dirname "$0")"
