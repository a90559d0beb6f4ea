"""Shared helpers: where the driver is, how to run it on a small input, how to read its output."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "cases"))
sys.path.insert(0, os.path.join(ROOT, "postprocess"))
sys.path.insert(0, os.path.join(ROOT, "tools"))

DRIVER = os.environ.get("DRYCONV_DRIVER", os.path.join(ROOT, "build", "dryconv"))
PYTHON = "/usr/bin/python3"

# The granular set-up of the small test inputs (the paper's grains, cases/params.py).
from granular_input import granular_setup as granular_header  # noqa: E402,F401



# The environment in which our cases start mpirun (lets Open MPI run as root, as here).
from run_case import mpi_environment as mpi_env  # noqa: E402,F401


def run_driver(workdir, script, ranks=1, extra=(), check=True):
    """Run the driver on `script` (text) in `workdir`; return (exit code, output)."""
    with open(os.path.join(workdir, "in.test"), "w") as f:
        f.write(script)
    cmd = [DRIVER, "-in", "in.test", "-log", "none", *extra]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks), "--oversubscribe"] + cmd
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, errors="replace",
                          env=mpi_env(),
                          timeout=600)
    out = proc.stdout + proc.stderr
    if check and proc.returncode != 0:
        raise AssertionError(f"driver failed ({proc.returncode}):\n{out[-3000:]}")
    return proc.returncode, out


def thermo_rows(output, first_column="Step"):
    """Rows of every thermo table in the output, as dicts keyed by the column headers.

    A table ends at the first line that is neither a row nor a LIGGGHTS warning.
    """
    rows, header = [], None
    for line in output.splitlines():
        words = line.split()
        if words and words[0] == first_column:
            header = words
        elif header and words and words[0].startswith("WARNING"):
            continue
        elif header and len(words) == len(header):
            try:
                rows.append(dict(zip(header, (float(w) for w in words))))
            except ValueError:
                header = None
        else:
            header = None
    return rows


@pytest.fixture
def driver():
    if not os.access(DRIVER, os.X_OK):
        pytest.fail(f"driver {DRIVER} not built: run `make build`")
    return DRIVER
