"""Shared helpers of the uvcodec tests: seeded vectors, the angle measure, damaged files, the uvc command line."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import uvcodec

ROOT = pathlib.Path(__file__).resolve().parents[2]


def unit_vectors(n, seed=1, dtype=np.float32):
    """n random unit vectors, uniform on the sphere, as (n, 3) of dtype."""
    v = np.random.default_rng(seed).standard_normal((n, 3))
    return (v / np.linalg.norm(v, axis=1, keepdims=True)).astype(dtype)


def angles_deg(reference, decoded, chunk=1 << 20):
    """Angle between each reference vector and its decoded vector, degrees, computed as `uvc stat`
    does (tools/uvc/error_stats.cpp), so that it matches the encoder's check bit for bit: the
    reference as the library reads it (float32), normalized in double by its inverse length, then
    atan2(|a x b|, a.b). In chunks, to bound memory."""
    out = np.empty(len(reference))
    for s in range(0, len(reference), chunk):
        r = np.asarray(reference[s:s + chunk], dtype=np.float32).astype(np.float64)
        d = np.asarray(decoded[s:s + chunk], dtype=np.float64)
        inv = 1.0 / np.sqrt(r[:, 0] * r[:, 0] + r[:, 1] * r[:, 1] + r[:, 2] * r[:, 2])
        a0, a1, a2 = r[:, 0] * inv, r[:, 1] * inv, r[:, 2] * inv
        b0, b1, b2 = d[:, 0], d[:, 1], d[:, 2]
        cx, cy, cz = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
        dot = a0 * b0 + a1 * b1 + a2 * b2
        out[s:s + chunk] = np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), dot) * (180.0 / 3.14159265358979323846)
    return out


def assert_damaged_bytes_raise(data, decode):
    """Truncations of a file raise Error TRUNCATED from decode and info(), flipped bits CORRUPT from decode."""
    for size in (len(data) - 1, len(data) // 2, 70, 9):
        for call in (decode, uvcodec.info):
            with pytest.raises(uvcodec.Error) as e:
                call(data[:size])
            assert e.value.code == uvcodec.Code.TRUNCATED
    for offset in (len(data) // 2, len(data) - 3, 30):  # payload, last chunk, header field
        bad = bytearray(data)
        bad[offset] ^= 0x10
        with pytest.raises(uvcodec.Error) as e:
            decode(bytes(bad))
        assert e.value.code == uvcodec.Code.CORRUPT


@pytest.fixture(scope="session")
def cli():
    """The `uvc` binary: $UVC_CLI (tools/scripts/test.sh sets it; then it must exist), else the
    default build folder's. Skipped, with the reason printed by `pytest -rs`, only when neither is set."""
    path = os.environ.get("UVC_CLI")
    if path:
        assert os.access(path, os.X_OK), f"UVC_CLI={path} is not an executable"
        return path
    default = ROOT / "build" / "tools" / "uvc" / "uvc"
    if default.exists():
        return str(default)
    pytest.skip("NO uvc COMMAND LINE: set UVC_CLI or build build/tools/uvc/uvc; the CLI comparisons did not run")


def run_cli(cli, *args):
    r = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, f"uvc {' '.join(map(str, args))}: {r.stderr}"
    return r.stdout
