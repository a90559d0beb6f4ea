"""A short case gives the same numbers, bit for bit, as the reference recorded in
tests/data/reference_case.json: a refactoring that changes any output is caught here.

The case covers the servo, both contact torques, a stiff and two soft heat fields (Chebyshev
stages), the flux compute, the energy budget and a restart between two parts. Only the data
rows are compared (comment and header lines may change); the reference is regenerated on
purpose with `DRYCONV_REGENERATE=1 python3 -m pytest tests/python/test_regression.py`."""

import hashlib
import json
import os
import subprocess

from helpers import CASE_COMMAND, ROOT, project_env

REFERENCE = os.path.join(ROOT, "tests", "data", "reference_case.json")
CASE = [
    "--I",
    "0.1",
    "--N",
    "300",
    "--strain",
    "0.6",
    "--tau",
    "0.01 1 100",
    "--seed",
    "4",
    "--checkpoint-strain",
    "0.3",
    "--warmup-strain",
    "0.3",
    "--energy-budget",
]
TABLES = (
    "timeseries.dat",
    "profile.dat",
    "fluxes.dat",
    "transients.dat",
    "budget.dat",
    "energy_budget.1.dat",
    "energy_budget.2.dat",
    "timeseries.prepare.dat",
)


def data_rows_digest(path):
    """sha256 of the lines that are not comments: the numbers a table holds."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for line in f:
            if not line.startswith(b"#"):
                digest.update(line)
    return digest.hexdigest()


def test_a_short_case_gives_the_reference_bits(tmp_path):
    proc = subprocess.run(
        [*CASE_COMMAND, *CASE, "--cases-dir", str(tmp_path), "--name", "ref"],
        capture_output=True,
        text=True,
        env=project_env(),
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    digests = {name: data_rows_digest(tmp_path / "ref" / name) for name in TABLES}
    if os.environ.get("DRYCONV_REGENERATE") == "1":
        with open(REFERENCE, "w") as f:
            json.dump({"case": CASE, "tables": digests}, f, indent=2)
    with open(REFERENCE) as f:
        reference = json.load(f)
    assert reference["case"] == CASE
    assert digests == reference["tables"]
