"""Compress the normals of an EXR normal map with uvcodec, then restore them into a new EXR.

    pip install OpenEXR
    python compress_exr_normals.py normals.exr --max-error 0.05 -o normals.uvc --restored back.exr

The normals are read from the channels N.x/N.y/N.z, X/Y/Z or R/G/B (the first found, or
--channels), as signed floats; --unsigned maps colours in [0, 1] to [-1, 1] first. Pixels whose
normal is NaN, infinite or zero are masked out, and come back exactly as they were. The file is an
image file (format 1.1, layout 1): the pixel grid, the mask and the channel names are in it.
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
    ap.add_argument("-o", "--output", required=True, help="the .uvc file to write")
    ap.add_argument("--max-error", type=float, default=0.05, help="the largest angle accepted, degrees (default 0.05)")
    ap.add_argument("--channels", help="three comma-separated channel names holding x, y, z")
    ap.add_argument("--unsigned", action="store_true", help="the channels hold (n + 1) / 2, as 8-bit normal maps do")
    ap.add_argument("--restored", help="decode the file again and write the normals to this EXR (float, same channel names)")
    a = ap.parse_args()

    normals, names = read_normals(a.input, a.channels.split(",") if a.channels else None, a.unsigned)
    h, w, _ = normals.shape
    valid = np.isfinite(normals).all(axis=-1) & (np.einsum("...i,...i->...", normals, normals) > 0)

    data = uvcodec.encode_image(normals, mask=valid, max_error=a.max_error, channels=list(names))
    with open(a.output, "wb") as f:
        f.write(data)
    info = uvcodec.info(data)
    print(f"{a.input}: {w}x{h}, {valid.sum()} normals ({h * w - valid.sum()} pixels without one) from {','.join(names)}")
    print(f"{a.output}: {len(data)} bytes, {info['bits_per_pixel']:.3f} bits/pixel, declared max error "
          f"{info['declared_max_error_deg']:.4g} deg")

    back, mask = uvcodec.decode_image(data)  # the same shape and dtype; masked pixels as they were
    err = angles_deg(normals[mask], back[mask])
    print(f"measured error: mean {err.mean():.4g} deg, max {err.max():.4g} deg (bound {a.max_error} deg)")
    if a.restored:
        channels = {c: np.ascontiguousarray(back[:, :, i]) for i, c in enumerate(info["image"]["channels"])}
        header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
        with OpenEXR.File(header, channels) as f:
            f.write(a.restored)
        print(f"{a.restored}: the restored normals")


if __name__ == "__main__":
    main()
