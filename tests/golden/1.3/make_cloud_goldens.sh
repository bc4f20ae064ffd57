#!/bin/bash
# Writes the format 1.3 cloud golden (cloud-octree.uvc: positions within 1e-3, reordered, so the
# positions stream is the octree, docs/cloud-codec.md; with faces, properties, a NaN point and a
# duplicate) and the dump of its decode (cloud-octree.expected), from test_cloud_file.cpp's
# make_octree_golden. Run once: a golden that exists must never change.
# Usage: make_cloud_goldens.sh BUILD_DIR
set -eu
"$1/tests/test_cloud_file" --gtest_also_run_disabled_tests --gtest_filter='CloudFile.DISABLED_WriteGoldens13'
