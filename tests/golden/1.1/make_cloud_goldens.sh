#!/bin/bash
# Writes the cloud goldens (cloud-*.uvc and the dump of their decode, cloud-*.expected) from the
# clouds test_cloud_file.cpp generates. Run once, when the cloud format is frozen: a golden that
# exists must never change (tests/golden/README.md). Usage: make_cloud_goldens.sh BUILD_DIR
set -eu
"$1/tests/test_cloud_file" --gtest_also_run_disabled_tests --gtest_filter='CloudFile.DISABLED_WriteGoldens'
