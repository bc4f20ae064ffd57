"""python/examples/compress_exr_normals.py on a normal map written with OpenEXR (tools/scripts/test.sh
installs it; without it the test is reported as skipped)."""
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, angles_deg

OpenEXR = pytest.importorskip("OpenEXR", reason="NO OpenEXR PACKAGE: the EXR example did not run (pip install OpenEXR)")


def test_exr_example_restores_the_normals_within_the_bound(tmp_path: pathlib.Path):
    h, w = 60, 80
    y, x = np.mgrid[0:h, 0:w] / 40.0
    n = np.stack([0.4 * np.sin(5 * x), 0.4 * np.cos(3 * y), np.ones_like(x)], -1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    n = n.astype(np.float32)
    n[:5, :7] = 0  # pixels without a normal
    channels = {c: np.ascontiguousarray(n[:, :, i]) for i, c in enumerate(("N.x", "N.y", "N.z"))}
    with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, channels) as f:
        f.write(str(tmp_path / "n.exr"))
    r = subprocess.run([sys.executable, ROOT / "python" / "examples" / "compress_exr_normals.py", tmp_path / "n.exr",
                        "-o", tmp_path / "n.uvc", "--max-error", "0.05", "--restored", tmp_path / "back.exr"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with OpenEXR.File(str(tmp_path / "back.exr"), separate_channels=True) as f:
        back = np.stack([f.channels()[c].pixels for c in ("N.x", "N.y", "N.z")], -1)
    assert np.array_equal(back[:5, :7], np.zeros((5, 7, 3), np.float32))
    valid = np.ones((h, w), bool)
    valid[:5, :7] = False
    assert angles_deg(n[valid], back[valid]).max() <= 0.05
