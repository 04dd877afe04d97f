"""Atomic writes: the old file survives any failure, no temporary file is left behind."""

from __future__ import annotations

import os

import numpy as np
import pytest
import xarray as xr

from monolayer.io.atomic import (
    atomic_path,
    atomic_write,
    atomic_write_bytes,
    atomic_write_text,
    make_temp,
    write_netcdf_atomic,
)


def test_a_failing_writer_keeps_the_old_file(tmp_path):
    path = tmp_path / "data.bin"
    atomic_write_bytes(path, b"good")

    def crash(fh):
        fh.write(b"partial")
        raise KeyboardInterrupt  # not an Exception: must still clean up

    with pytest.raises(KeyboardInterrupt):
        atomic_write(path, crash)
    assert path.read_bytes() == b"good"
    assert [p.name for p in tmp_path.iterdir()] == ["data.bin"]


def test_atomic_path_for_libraries_that_write_by_name(tmp_path):
    path = tmp_path / "sub" / "out.txt"  # the directory is created
    with atomic_path(path) as tmp:
        assert tmp.parent == path.parent and tmp.name.startswith(".out.txt.")
        assert tmp.suffix == ".txt" and not path.exists()
        tmp.write_text("new")
    assert path.read_text() == "new"
    with pytest.raises(RuntimeError), atomic_path(path) as tmp:
        tmp.write_text("half")
        raise RuntimeError("library failed")
    assert path.read_text() == "new"
    assert [p.name for p in path.parent.iterdir()] == ["out.txt"]


def test_files_get_normal_permissions(tmp_path):
    mask = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "a.txt", "x")
        tmp = make_temp(tmp_path / "b.txt")
    finally:
        os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o644
    assert tmp.stat().st_mode & 0o777 == 0o644 and tmp.name.endswith(".tmp")


def test_errors_name_the_path(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    target = blocker / "out.txt"  # its "directory" is a file
    with pytest.raises(OSError, match="out.txt"):
        atomic_write_text(target, "x")


def test_text_is_utf8_and_netcdf_round_trips(tmp_path):
    path = atomic_write_text(tmp_path / "t.txt", "Λ = 8, β = 0.5\n")
    assert path.read_bytes().decode("utf-8") == "Λ = 8, β = 0.5\n"
    ds = xr.Dataset({"v": ("x", np.arange(3.0))}, attrs={"status": "ok"})
    nc = write_netcdf_atomic(ds, tmp_path / "d.nc")
    with xr.open_dataset(nc, engine="h5netcdf") as back:
        xr.testing.assert_identical(back.load(), ds)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.nc", "t.txt"]
