"""pytest fixtures of the suite; the shared helpers are in helpers.py."""

import os

import pytest

from helpers import DRIVER, PACKING_GRAINS, compress


@pytest.fixture(autouse=True)
def benchmarks_md_in_tmp(tmp_path, monkeypatch):
    """No test writes the project's BENCHMARKS.md: a bench table a test forgets to catch goes
    to the test's own folder (bench_common writes it under its ROOT)."""
    from dryconv.studies import bench_common

    monkeypatch.setattr(bench_common, "ROOT", str(tmp_path))


@pytest.fixture
def driver():
    if not os.access(DRIVER, os.X_OK):
        pytest.fail(f"driver {DRIVER} not built: run `make build`")
    return DRIVER


@pytest.fixture(scope="module")
def packings(tmp_path_factory):
    made = {}

    def get(kappa, grains=PACKING_GRAINS):
        if (kappa, grains) not in made:
            made[(kappa, grains)] = compress(
                tmp_path_factory.mktemp(f"kappa{kappa:g}_N{grains}"), kappa, grains
            )
        return made[(kappa, grains)]

    return get
