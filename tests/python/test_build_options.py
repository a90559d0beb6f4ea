"""The build's options: the driver prints the version of VERSION, CMake finds a LIGGGHTS given
by LIGGGHTS_ROOT (as an install prefix and as a source tree) and refuses one that is not there,
and the package step is skipped when the tools are found."""

import os
import subprocess

import pytest

from helpers import DRIVER, ROOT

DEBIAN_HEADERS = "/usr/include/liggghts"
DEBIAN_LIBRARY = "/usr/lib/x86_64-linux-gnu/libliggghts.so.3"


def test_the_driver_prints_its_version_and_the_liggghts_one(driver):
    version = open(os.path.join(ROOT, "VERSION")).read().strip()
    out = subprocess.run([DRIVER, "-version"], capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    assert out.stdout == f"dryconv {version} (LIGGGHTS 3.8.0)\n"


def configure(build, root):
    proc = subprocess.run(
        ["cmake", "-S", ROOT, "-B", str(build), "-DBUILD_TESTING=OFF", f"-DLIGGGHTS_ROOT={root}"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    cache = {}
    if (build / "CMakeCache.txt").exists():
        for line in (build / "CMakeCache.txt").read_text().splitlines():
            if "=" in line and ":" in line.split("=", 1)[0]:
                key, value = line.split("=", 1)
                cache[key.split(":")[0]] = value
    return proc, cache


@pytest.mark.skipif(not os.path.exists(DEBIAN_LIBRARY), reason="needs Debian's libliggghts-dev")
def test_liggghts_root_finds_a_prefix_and_a_source_tree(tmp_path):
    proc, cache = configure(tmp_path / "prefix", "/usr")  # Debian's install as a prefix
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert cache["LIGGGHTS_INCLUDE_DIR"] == DEBIAN_HEADERS
    assert cache["LIGGGHTS_LIBRARY"].startswith("/usr/lib/")
    assert "LIGGGHTS 3.8.0:" in proc.stdout
    # a source tree: lammps.h, version_liggghts.h and libliggghts_mpi.so in src/
    src = tmp_path / "LIGGGHTS-PUBLIC" / "src"
    src.mkdir(parents=True)
    for name in os.listdir(DEBIAN_HEADERS):
        (src / name).symlink_to(os.path.join(DEBIAN_HEADERS, name))
    (src / "libliggghts_mpi.so").symlink_to(DEBIAN_LIBRARY)
    (src / "version_liggghts.h").write_text(
        '#define LIGGGHTS_VERSION "LIGGGHTS-PUBLIC 3.8.0, compiled 2026-12-16 by test"\n'
    )
    proc, cache = configure(tmp_path / "tree", src.parent)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert cache["LIGGGHTS_INCLUDE_DIR"] == str(src)
    assert cache["LIGGGHTS_LIBRARY"] == str(src / "libliggghts_mpi.so")
    # the same build folder pointed elsewhere searches again
    proc, cache = configure(tmp_path / "tree", "/usr")
    assert proc.returncode == 0 and cache["LIGGGHTS_INCLUDE_DIR"] == DEBIAN_HEADERS
    # and a root without LIGGGHTS is refused, naming it
    proc, _ = configure(tmp_path / "none", tmp_path / "nowhere")
    assert proc.returncode != 0
    assert f"LIGGGHTS_ROOT={tmp_path / 'nowhere'}: no lammps.h" in " ".join(proc.stderr.split())


def test_the_package_step_is_skipped_when_the_tools_are_found(tmp_path):
    """A dpkg-query first on PATH that records its calls (and says every package is there, so
    that nothing is installed): none when every tool is found."""
    calls = tmp_path / "calls"
    fake = tmp_path / "bin" / "dpkg-query"
    fake.parent.mkdir()
    fake.write_text(f"#!/bin/sh\necho \"$@\" >> {calls}\nprintf 'install ok installed'\n")
    fake.chmod(0o755)
    env = dict(
        os.environ,
        PATH=f"{fake.parent}:{os.environ['PATH']}",
        DEPS="auto",
        PYTHON="/usr/bin/python3",
    )
    script = os.path.join(ROOT, "tools", "install_deps.sh")
    found = subprocess.run(["bash", script], capture_output=True, text=True, env=env, timeout=60)
    assert found.returncode == 0, found.stderr
    assert not calls.exists(), calls.read_text()
    # a missing tool (no LIGGGHTS where it is said to be, nor an interpreter with numpy) asks
    # Debian; DEPS=no never does
    env.update(PYTHON=str(tmp_path / "no-python"))
    subprocess.run(["bash", script], capture_output=True, text=True, env=env, timeout=60)
    assert calls.exists()
    calls.unlink()
    subprocess.run(
        ["bash", script], capture_output=True, text=True, env=dict(env, DEPS="no"), timeout=60
    )
    assert not calls.exists()
