"""The friction's fluctuations (dryconv/read/stress_fluctuations.py) on series of known
statistics: white noise gives its std within the stated error, an error that shrinks as
1/sqrt(n); a friction that drops exactly when the agitation rises has correlation -1; a series
too short or without variation is refused; a case's steady window is the one summary.json
states."""

import json
import math

import numpy as np
import pytest

from dryconv.read import stress_fluctuations as sf


@pytest.mark.parametrize("n", [500, 2000])
def test_white_noise_gives_its_std_within_the_error(n):
    rng = np.random.default_rng(3)
    pulls, errors = [], []
    for _ in range(200):
        mu = 0.43 + rng.normal(0.0, 0.03, n)
        std, err, _ = sf.fluctuations(mu, rng.normal(1.0, 0.1, n))
        pulls.append((std - 0.03) / err)
        errors.append(err)
    # Gaussian samples: the std's error is std / sqrt(2 n); the block error takes the largest
    # over block lengths, so a little more, never less
    gauss = 0.03 / math.sqrt(2 * n)
    assert 0.9 < np.median(errors) / gauss < 1.6
    pulls = np.array(pulls)
    assert abs(pulls.mean()) < 0.3 and 0.5 < pulls.std() < 1.1  # the error covers the scatter


def test_friction_dropping_with_the_agitation_is_correlation_minus_one():
    ke = np.abs(np.sin(np.linspace(0.0, 40.0, 300))) + 0.1
    std, _, corr = sf.fluctuations(0.45 - 0.05 * ke, ke)
    assert corr == pytest.approx(-1.0, abs=1e-12)
    assert std == pytest.approx(0.05 * np.std(ke), rel=1e-12)


def test_short_or_flat_series_are_refused():
    ke = np.linspace(1.0, 2.0, sf.MIN_SAMPLES)
    assert sf.fluctuations(np.full(sf.MIN_SAMPLES - 1, 0.4), ke[:-1]) is None
    assert sf.fluctuations(np.full(sf.MIN_SAMPLES, 0.4), ke) is None  # mu does not vary
    assert sf.fluctuations(np.linspace(0.3, 0.5, sf.MIN_SAMPLES), np.ones(sf.MIN_SAMPLES)) is None
    assert sf.fluctuations(np.ones(sf.MIN_SAMPLES), ke[:-1]) is None  # lengths differ


def write_case(folder, strain, mu, ke, steady=True, window=(2.0, 4.0), grains=100):
    folder.mkdir()
    names = "step strain height nu sigma_yy sigma_xy mu z ke_fluct"
    rows = [
        f"{k} {s!r} 10.0 0.6 1.0 {m!r} {m!r} 5.4 {e!r}"
        for k, (s, m, e) in enumerate(zip(strain, mu, ke))
    ]
    (folder / "timeseries.dat").write_text(f"# {names}\n" + "\n".join(rows) + "\n")
    summary = {"steady": steady, "strain_avg": list(window), "N": grains}
    (folder / "summary.json").write_text(json.dumps(summary))


def test_a_case_uses_its_steady_window_and_energy_per_grain(tmp_path):
    strain = np.arange(0.0, 5.0, 0.01)
    rng = np.random.default_rng(5)
    inside = (strain >= 2.0) & (strain <= 4.0)
    mu = np.where(inside, 0.43 + rng.normal(0.0, 0.02, len(strain)), 5.0)  # 5: outside only
    ke = 100 * (1.0 + rng.random(len(strain)))
    write_case(tmp_path / "case", strain, mu, ke)
    std, err, corr = sf.case_fluctuations(tmp_path / "case")
    assert std == pytest.approx(np.std(mu[inside]), rel=1e-12)
    assert corr == pytest.approx(np.corrcoef(mu[inside], ke[inside])[0, 1], rel=1e-12)
    write_case(tmp_path / "unsteady", strain, mu, ke, steady=False)
    assert sf.case_fluctuations(tmp_path / "unsteady") is None
    assert sf.case_fluctuations(tmp_path / "missing") is None


def test_a_summary_already_read_is_used_not_read_again(tmp_path):
    strain = np.arange(0.0, 5.0, 0.01)
    mu = 0.43 + 0.01 * np.sin(40 * strain)
    write_case(tmp_path / "case", strain, mu, 1.0 + strain)
    summary = json.loads((tmp_path / "case" / "summary.json").read_text())
    (tmp_path / "case" / "summary.json").unlink()  # a report that read it passes it on
    std, _, _ = sf.case_fluctuations(tmp_path / "case", summary)
    inside = (strain >= 2.0) & (strain <= 4.0)
    assert std == pytest.approx(np.std(mu[inside]), rel=1e-12)
    assert sf.case_fluctuations(tmp_path / "case") is None  # nor read when none is passed


def test_consecutive_windows():
    assert sf.windows((2.0, 12.0), 5.0) == [(2.0, 7.0), (7.0, 12.0)]
    assert sf.windows((2.0, 12.5), 5.0) == [(2.0, 7.0), (7.0, 12.0)]  # 0.5 left: dropped
    assert sf.windows((2.0, 15.0), 5.0) == [(2.0, 7.0), (7.0, 12.0), (12.0, 15.0)]


def test_the_command_prints_the_window_and_sub_windows(tmp_path, capsys):
    strain = np.arange(0.0, 12.0, 0.01)
    rng = np.random.default_rng(7)
    mu = 0.43 + np.where(strain < 7.0, 0.01, 0.03) * rng.normal(0.0, 1.0, len(strain))
    write_case(tmp_path / "run", strain, mu, 100 * (1 + rng.random(len(strain))), window=(2, 12))
    write_case(tmp_path / "short", strain[:30], mu[:30], np.ones(30) + strain[:30])
    code = sf.main([str(tmp_path / "run"), str(tmp_path / "short"), "--window", "5"])
    lines = capsys.readouterr().out.splitlines()
    rows = [line.split(" | ") for line in lines if line.startswith("| run |")]
    assert [r[1] for r in rows] == ["2.00-12.00", "2.00-7.00", "7.00-12.00"]
    stds = [float(r[3].split(" ± ")[0]) for r in rows]
    assert stds[1] == pytest.approx(0.01, rel=0.2) and stds[2] == pytest.approx(0.03, rel=0.2)
    assert code == 2 and any("short: no steady window" in line for line in lines)


def test_the_command_gives_each_windows_diffusivity(tmp_path, capsys):
    """D_yy per window: the mean of Cov(dy, v_y) over its rows over the shear rate (the
    covariance estimator of summary.json); '-' for a case without fix displacement/y's table."""
    strain = np.arange(0.0, 12.0, 0.01)
    rng = np.random.default_rng(11)
    mu = 0.43 + 0.02 * rng.normal(0.0, 1.0, len(strain))
    write_case(tmp_path / "run", strain, mu, 1.0 + rng.random(len(strain)), window=(2, 12))
    covariance = np.where(strain < 7.0, 0.6e-3, 1.2e-3)  # D_yy 0.2 then 0.4 at gammadot 3e-3
    rows = "\n".join(f"{x!r} {c!r}" for x, c in zip(strain, covariance))
    (tmp_path / "run" / "transients.dat").write_text(f"# strain dy_vy_covariance\n{rows}\n")
    (tmp_path / "run" / "params.json").write_text(json.dumps({"shear_rate": 3e-3}))
    write_case(tmp_path / "bare", strain, mu, 1.0 + strain, window=(2, 12))
    assert sf.main([str(tmp_path / "run"), str(tmp_path / "bare"), "--window", "5"]) == 0
    lines = capsys.readouterr().out.splitlines()
    d = [line.split(" | ")[5] for line in lines if line.startswith("| run |")]
    values = [float(x.split(" ± ")[0]) for x in d]
    whole = covariance[(strain >= 2) & (strain <= 12)].mean() / 3e-3
    assert values == [pytest.approx(whole, rel=1e-3), pytest.approx(0.2), pytest.approx(0.4)]
    assert all(line.endswith("| - |") for line in lines if line.startswith("| bare |"))


@pytest.mark.parametrize("window", ["0", "-5"])
def test_a_window_of_no_strain_is_refused(window, tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        sf.main([str(tmp_path), "--window", window])
    assert stop.value.code == 2 and "--window takes a strain > 0" in capsys.readouterr().err
