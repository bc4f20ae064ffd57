"""Compress the normals of an EXR normal map with uvcodec, then restore them into a new EXR.

    pip install OpenEXR
    python compress_exr_normals.py normals.exr --max-error 0.05 -o normals.uvc --restored back.exr

The normals are read from the channels N.x/N.y/N.z, X/Y/Z or R/G/B (the first found, or
--channels), as signed floats; --unsigned maps colours in [0, 1] to [-1, 1] first. Pixels whose
normal is NaN, infinite or zero are left out and restored as (0, 0, 0). uvcodec compresses them as a
set, which reorders them: the permutation (one uint32 per pixel) is written beside the .uvc file,
as `uvc encode --permutation` does. (uvcodec.encode_image will keep the pixel order without it
once the container has its image layout.)
"""
import argparse
import sys

import numpy as np
import OpenEXR

import uvcodec

CHANNEL_SETS = (("N.x", "N.y", "N.z"), ("X", "Y", "Z"), ("R", "G", "B"))


def read_normals(path, names=None, unsigned=False):
    """(normals (H, W, 3) float32, the channel names read) from an EXR file."""
    with OpenEXR.File(path, separate_channels=True) as f:
        channels = f.channels()
        if names is None:
            names = next((s for s in CHANNEL_SETS if all(c in channels for c in s)), None)
            if names is None:
                sys.exit(f"{path}: no N.x/N.y/N.z, X/Y/Z or R/G/B channels (found {', '.join(channels)}); use --channels")
        n = np.stack([np.asarray(channels[c].pixels, dtype=np.float32) for c in names], axis=-1)
    return (2 * n - 1 if unsigned else n), names


def angles_deg(a, b):
    """Angle between rows of a and b in degrees, in double: atan2(|a x b|, a.b) keeps small angles."""
    a = a.astype(np.float64) / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b.astype(np.float64)
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.einsum("ij,ij->i", a, b)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("input", help="the EXR normal map")
    ap.add_argument("-o", "--output", required=True, help="the .uvc file to write (its permutation goes to OUTPUT.perm.npy)")
    ap.add_argument("--max-error", type=float, default=0.05, help="the largest angle accepted, degrees (default 0.05)")
    ap.add_argument("--channels", help="three comma-separated channel names holding x, y, z")
    ap.add_argument("--unsigned", action="store_true", help="the channels hold (n + 1) / 2, as 8-bit normal maps do")
    ap.add_argument("--restored", help="decode the file again and write the normals to this EXR (float, same channel names)")
    a = ap.parse_args()

    normals, names = read_normals(a.input, a.channels.split(",") if a.channels else None, a.unsigned)
    h, w, _ = normals.shape
    flat = normals.reshape(-1, 3)
    valid = np.isfinite(flat).all(axis=1) & (np.einsum("ij,ij->i", flat, flat) > 0)
    pixels = np.flatnonzero(valid)  # the input index of each normal given to the encoder

    data, perm = uvcodec.encode(flat[pixels], max_error=a.max_error, return_permutation=True)
    order = pixels[perm].astype(np.uint32)  # for each normal of the file, its pixel (y * width + x)
    with open(a.output, "wb") as f:
        f.write(data)
    np.save(a.output + ".perm.npy", order)
    info = uvcodec.info(data)
    print(f"{a.input}: {w}x{h}, {len(pixels)} normals ({h * w - len(pixels)} pixels without one) from {','.join(names)}")
    print(f"{a.output}: {len(data)} bytes, {info['bits_per_vector']:.3f} bits/normal, declared max error "
          f"{info['declared_max_error_deg']:.4g} deg; permutation {order.nbytes} bytes")

    back = uvcodec.decode(data)
    err = angles_deg(flat[order], back)
    print(f"measured error: mean {err.mean():.4g} deg, max {err.max():.4g} deg (bound {a.max_error} deg)")
    if a.restored:
        restored = np.zeros_like(flat)
        restored[order] = back
        restored = restored.reshape(h, w, 3)
        channels = {c: np.ascontiguousarray(restored[:, :, i]) for i, c in enumerate(names)}
        header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
        with OpenEXR.File(header, channels) as f:
            f.write(a.restored)
        print(f"{a.restored}: the restored normals")


if __name__ == "__main__":
    main()
