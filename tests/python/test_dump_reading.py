"""Reading a case's dumps (dryconv/read/dumps.py): a dump is parsed once while it is unchanged
(the reports read a case's last dumps for two measures), every caller gets its own copy, and a
dump rewritten since is parsed again."""

import os

import numpy as np

from dryconv.read import dumps, vtk_legacy


def write_dump(case, step, vx):
    post = case / "post"
    post.mkdir(parents=True, exist_ok=True)
    points = np.arange(12.0).reshape(4, 3)
    vtk_legacy.write_polydata(
        post / f"grains_{step}.vtk",
        points,
        {"VERTICES": [[i] for i in range(4)]},
        point_data={"vx": np.full(4, vx)},
    )


def test_a_dump_is_parsed_once_and_each_caller_gets_its_own_copy(tmp_path, monkeypatch):
    parsed = []
    real = vtk_legacy.read
    monkeypatch.setattr(vtk_legacy, "read", lambda path: parsed.append(path) or real(path))
    dumps._parsed.cache_clear()
    write_dump(tmp_path, 100, 1.5)
    first, cols, _ = dumps.read_grains(str(tmp_path), 100)
    cols["vx"][:] = -7.0  # a caller changing its arrays in place
    first.points[:] = 0.0
    again, cols_again, _ = dumps.read_grains(str(tmp_path), 100)
    assert len(parsed) == 1
    assert np.all(cols_again["vx"] == 1.5) and again.points[3, 2] == 11.0


def test_a_rewritten_dump_is_parsed_again(tmp_path):
    dumps._parsed.cache_clear()
    write_dump(tmp_path, 100, 1.5)
    assert np.all(dumps.read_grains(str(tmp_path), 100)[1]["vx"] == 1.5)
    path = tmp_path / "post" / "grains_100.vtk"
    stat = path.stat()
    write_dump(tmp_path, 100, 2.5)  # same size: only the time tells
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    assert np.all(dumps.read_grains(str(tmp_path), 100)[1]["vx"] == 2.5)
