"""The watchdog on every LIGGGHTS child (dryconv/run/liggghts.py): a run that spins without
writing a thermo row is stopped after `stall` CPU seconds, one that is merely starved (a loaded
machine, `nice`) is left alone, and one asleep for good is stopped by the wall-clock backstop.
The children here are small Python programs that print rows as LIGGGHTS does."""

import sys
import time

import pytest

from dryconv.core.errors import CaseError
from dryconv.run import liggghts

ROW = "print('Step Atoms strain', flush=True); print('  10 100 0.01', flush=True)"


def child(body):
    return [sys.executable, "-c", f"{ROW}\n{body}"]


def test_a_child_that_spins_without_rows_is_stopped_by_its_cpu_time(tmp_path):
    start = time.time()
    with pytest.raises(CaseError) as err:
        liggghts.run_liggghts(str(tmp_path), child("while True: pass"), stall=2.0)
    message = str(err.value)
    assert "of CPU time without writing a thermo row" in message and "(a hang)" in message
    assert time.time() - start < 60  # 2 s of CPU, then at most a second to notice
    assert (tmp_path / "stdout.txt").read_text().startswith("Step Atoms strain")


def test_a_starved_child_is_not_stopped(tmp_path):
    """No row for 4 s of wall time but almost no CPU used (it sleeps, as a process starved of
    CPU would seem to): it runs to its end. The wall-clock watchdog before stopped it after
    `stall` = 1.5 s."""
    body = "import time; time.sleep(4); print('  20 100 0.02', flush=True)"
    wall = liggghts.run_liggghts(str(tmp_path), child(body), stall=1.5)
    assert wall > 4.0
    assert "  20 100 0.02" in (tmp_path / "stdout.txt").read_text()


def test_a_child_asleep_for_good_is_stopped_by_the_wall_clock_backstop(tmp_path, monkeypatch):
    monkeypatch.setattr(liggghts, "WALL_BACKSTOP_FACTOR", 40.0)  # 40 x 0.1 s
    start = time.time()
    with pytest.raises(CaseError) as err:
        liggghts.run_liggghts(str(tmp_path), child("import time; time.sleep(600)"), stall=0.1)
    assert "of wall time while using 0 s of CPU" in str(err.value)
    assert 4.0 <= time.time() - start < 30


def test_the_cpu_time_of_a_process_tree_counts_its_children(tmp_path):
    """An mpirun's ranks are its children: their CPU time is the run's."""
    import subprocess

    spin = "import time\nt = time.process_time()\nwhile time.process_time() - t < 1.5: pass"
    parent = subprocess.Popen(
        [
            sys.executable,
            "-c",
            f"import subprocess, sys; subprocess.run([sys.executable, '-c', {spin!r}])",
        ]
    )
    try:
        time.sleep(1.2)
        used = liggghts.tree_cpu_seconds(parent.pid)
        assert used is not None and used > 0.5  # the child's spinning, not the parent's sleep
    finally:
        parent.wait(timeout=30)
