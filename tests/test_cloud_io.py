"""Cloud files: every format round-trips; bad files give one clear CloudError."""

from __future__ import annotations

import numpy as np
import pytest

from app.cloud_io import read_cloud, write_cloud
from app.errors import CloudError
from tests.conftest import real, write


@pytest.mark.parametrize("ext", [".ply", ".pcd", ".xyz", ".npy"])
def test_round_trip(tmp_path, ext):
    pts = np.random.default_rng(1).uniform(-5, 5, (500, 3))
    path = tmp_path / f"c{ext}"
    write_cloud(path, pts)
    back = read_cloud(path)
    assert back.shape == (500, 3)
    assert np.allclose(back, pts, atol=1e-4 if ext != ".xyz" else 1e-4 + 5e-5)


def test_nans_dropped_and_organised_clouds_flattened(tmp_path):
    arr = np.random.default_rng(2).uniform(0, 1, (4, 5, 3))
    arr[0, 0] = np.nan
    arr[1, 2, 1] = np.inf
    np.save(tmp_path / "o.npy", arr)
    assert read_cloud(tmp_path / "o.npy").shape == (18, 3)


def test_real_binary_compressed_pcd_and_organised_pcd():
    room = read_cloud(real("room_scan1.pcd"))
    assert room.shape == (112586, 3)
    cam = read_cloud(real("capture0001.pcd"))      # 640 x 480 with NaNs
    assert 0 < len(cam) < 640 * 480 and np.isfinite(cam).all()


@pytest.mark.parametrize("name, content, words", [
    ("empty.xyz", "", "empty"),
    ("words.xyz", "1 2 3\nfour five six\n", "line 2"),
    ("short.xyz", "1 2\n", "expected x y z"),
    ("notply.ply", "hello", "PLY header"),
    ("notpcd.pcd", "VERSION .7\nFIELDS a b\nDATA ascii\n", "x y z"),
    ("cloud.txt", "1 2 3\n", "unknown cloud format"),
    ("huge.xyz", "1e9 0 0\n", "expected metres"),
])
def test_bad_files(tmp_path, name, content, words):
    path = write(tmp_path, name, content)
    with pytest.raises(CloudError) as err:
        read_cloud(path)
    assert words in str(err.value) and str(path) in str(err.value)


def test_truncated_pcd_and_npy(tmp_path):
    good = tmp_path / "g.pcd"
    write_cloud(good, np.random.default_rng(3).uniform(0, 1, (2000, 3)))
    data = good.read_bytes()
    (tmp_path / "t.pcd").write_bytes(data[: len(data) // 3])
    with pytest.raises(CloudError):
        read_cloud(tmp_path / "t.pcd")
    np.save(tmp_path / "g.npy", np.zeros((1000, 3)))
    raw = (tmp_path / "g.npy").read_bytes()
    (tmp_path / "t.npy").write_bytes(raw[:200])
    with pytest.raises(CloudError):
        read_cloud(tmp_path / "t.npy")
    with pytest.raises(CloudError, match="no such"):
        read_cloud(tmp_path / "missing.ply")


def test_write_is_atomic(tmp_path):
    with pytest.raises(CloudError):
        write_cloud(tmp_path / "no-dir" / "c.ply", np.zeros((3, 3)))
    assert not list(tmp_path.rglob("*.ply"))


def test_absurdly_large_clouds_are_refused_before_loading(tmp_path):
    """A header that promises too many points is refused without reading the data."""
    big = np.lib.format.open_memmap(tmp_path / "big.npy", mode="w+", dtype=np.float32,
                                    shape=(70_000_000, 3))     # a sparse file: no disk used
    del big
    with pytest.raises(CloudError, match="too many"):
        read_cloud(tmp_path / "big.npy")
    ply = tmp_path / "big.ply"
    ply.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 90000000\n"
                    b"property float x\nproperty float y\nproperty float z\nend_header\n")
    with pytest.raises(CloudError, match="too many"):
        read_cloud(ply)
    pcd = write(tmp_path, "big.pcd", "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                "COUNT 1 1 1\nWIDTH 80000000\nHEIGHT 1\nPOINTS 80000000\nDATA binary\n")
    with pytest.raises(CloudError, match="too many"):
        read_cloud(pcd)
