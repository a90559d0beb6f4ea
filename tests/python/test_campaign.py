"""The campaign (dryconv/studies/campaign.py through `make campaign-runs`): killed in the middle, it
resumes without redoing finished work and ends with the same results as a run never killed;
the Slurm job array it writes runs the same cases."""

import os
import shlex
import signal
import subprocess
import time

from helpers import CAMPAIGN_COMMAND, ROOT, project_env

GRID = ["CAMPAIGN_I=0.1 0.05", "CAMPAIGN_TAU=1 100", "N=200", "STRAIN=2", "CAMPAIGN_PRESET=quick"]
OUTPUTS = ("timeseries.dat", "fluxes.dat", "transients.dat", "summary.json")


def make_campaign(cases_dir, **popen):
    cmd = ["make", "-s", "-C", ROOT, "-j1", "campaign-runs", *GRID, f"CASES_DIR={cases_dir}"]
    if popen:
        return subprocess.Popen(
            cmd,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            env=project_env(),
            start_new_session=True,
        )
    return subprocess.run(cmd, capture_output=True, text=True, env=project_env(), timeout=600)


def finished(cases_dir):
    return sorted(p.name for p in cases_dir.iterdir() if (p / "summary.json").exists())


def test_a_killed_campaign_resumes_and_ends_with_the_same_results(tmp_path):
    whole = tmp_path / "whole"
    done = make_campaign(whole)
    assert done.returncode == 0, done.stdout + done.stderr
    names = finished(whole)
    assert len(names) == 2 and all("_tau1-100_" in n for n in names)

    killed = tmp_path / "killed"
    proc = make_campaign(killed, popen=True)
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if list(killed.glob("*.partial/part1.done")):
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert len(finished(killed)) < 2, "the campaign ended before the kill"
    again = make_campaign(killed)
    assert again.returncode == 0, again.stdout + again.stderr
    assert finished(killed) == names
    for name in names:
        for out in OUTPUTS[:3]:
            assert (killed / name / out).read_bytes() == (whole / name / out).read_bytes()
    # a third run redoes nothing
    third = make_campaign(killed)
    assert third.stdout.count("already finished") == 2
    # and the cost table of make bench lists both cases
    table = subprocess.run(
        [
            *CAMPAIGN_COMMAND,
            "times",
            "--I",
            "0.1 0.05",
            "--tau",
            "1 100",
            "--preset",
            "quick",
            "--cases-dir",
            str(killed),
        ],
        capture_output=True,
        text=True,
        env=project_env(),
    )
    assert table.returncode == 0, table.stderr
    assert table.stdout.count("| 200 | 2 |") == 2


def slurm_script(tmp_path, *variables):
    """campaign.sbatch as `make campaign-slurm` writes it (into tmp_path)."""
    path = tmp_path / "campaign.sbatch"
    out = subprocess.run(
        ["make", "-s", "-C", ROOT, "campaign-slurm", *variables, f"SLURM_SCRIPT={path}"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 0, out.stderr
    script = path.read_text()
    assert subprocess.run(["bash", "-n"], input=script, text=True).returncode == 0
    return script


def listing(args):
    out = subprocess.run(
        [*CAMPAIGN_COMMAND, "list", *args], capture_output=True, text=True, env=project_env()
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.splitlines()


def test_the_slurm_array_runs_the_campaign_cases(tmp_path):
    """Every case option reaches the array task's `campaign run` (it gets the argument list of
    `make campaign`), the logs go to the cases folder by absolute paths and are appended
    across requeues, and a case's ranks stay on one node."""
    cases = tmp_path / "elsewhere" / "cases"  # not there yet: written with the script
    python = tmp_path / "site" / "python3"  # another interpreter (make runs it too)
    python.parent.mkdir()
    python.symlink_to("/usr/bin/python3")
    variables = [
        *GRID,
        f"CASES_DIR={cases}",
        "HEAT_METHOD=euler",
        "KAPPA=1e-4",
        "M=0.2",
        "TORQUES=none",
        "VTK_STRAIN=0.5",
        "ENERGY_BUDGET=yes",
        "CAMPAIGN_NP=2",
        "LAUNCHER=srun --mpi=pmix",
        "SLURM_SETUP=module load openmpi/4.1",
        f"PYTHON={python}",
        "HOURS=2",
        "SLURM_PARTITION=short",
    ]
    script = slurm_script(tmp_path, *variables)
    lines = script.splitlines()
    for directive in (
        "--array=0-1",
        "--nodes=1",
        "--ntasks=2",
        "--time=2:00:00",
        f"--output={cases}/campaign-%A_%a.out",
        "--open-mode=append",
        "--partition=short",
    ):
        assert f"#SBATCH {directive}" in lines, directive
    assert cases.is_dir()
    setup, run = lines.index("module load openmpi/4.1"), [ln for ln in lines if "exec " in ln][0]
    assert setup < lines.index(run)
    words = shlex.split(run)
    assert words[:7] == [
        "exec",
        str(python),
        "-m",
        "dryconv",
        "campaign",
        "run",
        "$SLURM_ARRAY_TASK_ID",
    ]
    # the cases of the array task's arguments are those of make campaign, option for option
    dry = subprocess.run(
        ["make", "-n", "-s", "-C", ROOT, "campaign-runs", *variables],
        capture_output=True,
        text=True,
        timeout=60,
    ).stdout.splitlines()
    made = shlex.split([ln for ln in dry if "campaign run 0" in ln][0])
    from_make = listing(made[made.index("run") + 2 :])
    assert listing(words[7:]) == from_make and len(from_make) == 2
    assert "--I=0.05" in from_make[0] and "--I=0.1" in from_make[1]
    for option in (
        "--heat-method=euler",
        "--kappa=1e-4",
        "--servo-mass=0.2",
        "--torques=none",
        "--vtk-strain=0.5",
        "--energy-budget=yes",
        "--np=2",
        "--N=200",
        "--strain=2",
        "'--launcher=srun --mpi=pmix'",
        f"--cases-dir={cases}",
    ):
        assert option in from_make[0], option


def test_seeds_give_one_case_per_inertial_number_and_seed(tmp_path):
    grid = [
        "--I",
        "0.1 0.05",
        "--tau",
        "1 100",
        "--preset",
        "quick",
        "--seeds",
        "1 2",
        "--cases-dir",
        str(tmp_path),
    ]
    listing = subprocess.run(
        [*CAMPAIGN_COMMAND, "list", *grid], capture_output=True, text=True, env=project_env()
    ).stdout.splitlines()
    order = [(ln.split("--I=")[1].split()[0], ln.split("--seed=")[1].split()[0]) for ln in listing]
    assert order == [("0.05", "1"), ("0.05", "2"), ("0.1", "1"), ("0.1", "2")]
    # make runs as many tasks, and the Slurm array has as many
    dry = subprocess.run(
        [
            "make",
            "-n",
            "-s",
            "-C",
            ROOT,
            "campaign-runs",
            *GRID,
            "CAMPAIGN_SEEDS=1 2",
            f"CASES_DIR={tmp_path}",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert dry.stdout.count("dryconv campaign run") == 4
    script = slurm_script(tmp_path, *GRID, "CAMPAIGN_SEEDS=1 2", f"CASES_DIR={tmp_path}")
    assert "#SBATCH --array=0-3" in script and "'--seeds=1 2'" in script
    bad = subprocess.run(
        [*CAMPAIGN_COMMAND, "list", *grid[:-4], "--seeds", "one"],
        capture_output=True,
        text=True,
        env=project_env(),
    )
    assert bad.returncode == 2 and "CAMPAIGN_SEEDS" in bad.stderr
