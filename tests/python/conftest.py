"""pytest fixtures of the suite; the shared helpers are in helpers.py."""

import os

import pytest

from helpers import DRIVER, PACKING_GRAINS, compress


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
