"""The same contract as the command line: uvcodec.encode writes the bytes `uvc encode` writes, info()
is `uvc stat --json`, and each reads the other's files."""
import json

import numpy as np
import pytest

import uvcodec
from conftest import run_cli, unit_vectors

CASES = [
    ([], dict()),
    (["-q", "sf", "-b", "20", "-w", "9"], dict(quantizer="sf", bits=20, window_bits=9)),
    (["-b", "12", "--no-mapping"], dict(bits=12, mapping=False)),
    (["--precise", "--margin", "0.3"], dict(precise=True, margin=0.3)),
    (["--max-error", "0.1"], dict(max_error=0.1)),
    (["--max-error", "0.003", "--keep-invalid"], dict(max_error=0.003, keep_invalid=True)),
    (["--keep-invalid", "-j", "1"], dict(keep_invalid=True, threads=1)),
]


@pytest.fixture(scope="module", params=[np.float32, np.float64], ids=["f32", "f64"])
def source(request, tmp_path_factory):
    v = unit_vectors(40000, seed=31, dtype=request.param)
    v[123] = np.nan  # for the --keep-invalid cases; the others get a copy without it
    path = tmp_path_factory.mktemp("cli") / "v.npy"
    np.save(path, v)
    return v, path


@pytest.mark.parametrize("args,options", CASES, ids=lambda c: " ".join(c) if isinstance(c, list) else None)
def test_same_bytes_as_uvc_encode(cli, tmp_path, source, args, options):
    v, path = source
    if not options.get("keep_invalid"):
        v = v.copy()
        v[123] = 1
        path = tmp_path / "valid.npy"
        np.save(path, v)
    run_cli(cli, "encode", path, "-o", tmp_path / "f.uvc", "-p", tmp_path / "p.npy", "--quiet", *args)
    data, perm = uvcodec.encode(v, return_permutation=True, **options)
    assert data == (tmp_path / "f.uvc").read_bytes()
    assert np.array_equal(np.load(tmp_path / "p.npy").astype(np.uint64), perm)


def test_info_is_uvc_stat_json(cli, tmp_path):
    v = unit_vectors(30000, seed=32)
    v[7] = 0
    for options in (dict(keep_invalid=True), dict(quantizer="sf", bits=22, mapping=False, keep_invalid=True),
                    dict(max_error=0.02, keep_invalid=True)):
        data = uvcodec.encode(v, **options)
        (tmp_path / "f.uvc").write_bytes(data)
        stat = json.loads(run_cli(cli, "stat", tmp_path / "f.uvc", "--json"))
        assert stat.pop("file") == str(tmp_path / "f.uvc")
        inf = uvcodec.info(data)
        assert list(inf) == list(stat) and inf == stat


def test_each_decodes_the_others_files(cli, tmp_path):
    v = unit_vectors(30000, seed=33)
    np.save(tmp_path / "v.npy", v)
    run_cli(cli, "encode", tmp_path / "v.npy", "-o", tmp_path / "cli.uvc", "--quiet", "--max-error", "0.05")
    (tmp_path / "py.uvc").write_bytes(uvcodec.encode(v, quantizer="sf"))
    for name in ("cli", "py"):
        run_cli(cli, "decode", tmp_path / f"{name}.uvc", "-o", tmp_path / f"{name}.npy")
        assert np.array_equal(np.load(tmp_path / f"{name}.npy"), uvcodec.decode((tmp_path / f"{name}.uvc").read_bytes()))
