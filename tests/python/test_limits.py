"""max_count= of decode, decode_image and decode_cloud: the command line's output limit
(max(2^24, 64 x the file's bytes) by default, 0: none), raised as Code.LIMIT before anything is
allocated, on the hostile files of tests/golden/hostile and on ordinary ones."""
import numpy as np
import pytest

import uvcodec
from uvcodec import Code, Error
from conftest import ROOT, unit_vectors

HOSTILE = ROOT / "tests" / "golden" / "hostile"


def limit_error(call, *args, **kwargs):
    with pytest.raises(Error) as info:
        call(*args, **kwargs)
    assert info.value.code == Code.LIMIT, repr(info.value)
    return info.value


@pytest.mark.parametrize("name, decode", [
    ("set_one_cell_2p32m1", uvcodec.decode), ("set_one_cell_2p26", uvcodec.decode),
    ("image_65535x65535", uvcodec.decode_image), ("image_4096x4096", uvcodec.decode_image),
    ("cloud_points_2p32m1", uvcodec.decode_cloud), ("cloud_points_2p28", uvcodec.decode_cloud),
])
def test_hostile_files_stop_at_the_limit(name, decode):
    data = (HOSTILE / f"{name}.uvc").read_bytes()
    if name == "image_4096x4096":  # 2^24 pixels: at the default limit, so decoded, and its short stripes refused
        with pytest.raises(Error) as info:
            decode(data)
        assert info.value.code == Code.CORRUPT
    else:
        e = limit_error(decode, data)  # the default: 2^24 for files this small
        assert str(1 << 24) in e.message, e.message
    limit_error(decode, data, max_count=16)


@pytest.mark.parametrize("max_count", [-1, 1.5, True, 1 << 64, "16"])
def test_bad_limits_are_refused(max_count):
    data = uvcodec.encode(unit_vectors(10))
    with pytest.raises(Error) as info:
        uvcodec.decode(data, max_count=max_count)
    assert info.value.code == Code.ARGUMENT


def test_limits_at_the_declared_count():
    v = unit_vectors(100)
    data = uvcodec.encode(v, max_error=0.5)
    assert uvcodec.decode(data, max_count=100).shape == (100, 3)
    assert uvcodec.decode(data, max_count=0).shape == (100, 3)
    limit_error(uvcodec.decode, data, max_count=99)

    normals = np.zeros((6, 7, 3), np.float32)
    normals[..., 2] = 1
    img = uvcodec.encode_image(normals, max_error=0.5)
    back, mask = uvcodec.decode_image(img, max_count=42)
    assert back.shape == (6, 7, 3) and mask.all()
    limit_error(uvcodec.decode_image, img, max_count=41)

    positions = np.arange(30, dtype=np.float32).reshape(10, 3)
    cloud = uvcodec.encode_cloud(positions, unit_vectors(10), keep_order=True)
    assert uvcodec.decode_cloud(cloud, max_count=10)["positions"].shape == (10, 3)
    limit_error(uvcodec.decode_cloud, cloud, max_count=9)
