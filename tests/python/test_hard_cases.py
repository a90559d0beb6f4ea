"""Hard cases stay numerically stable (`make soak` runs them long; here short and small):
each runs its whole length with no lost grains, no NaN, a servo that neither rings nor drifts,
STD(T~) well inside the profile's span, the heat budget closed to round-off and the energy
budget (fix energy/budget) within its tolerance."""

import pytest

from dryconv.read import energy_budget
from dryconv.studies import soak
from dryconv.studies.soak_health import check


@pytest.mark.parametrize("name", list(soak.CASES))
def test_a_hard_case_runs_healthy(tmp_path, name):
    _, args = soak.CASES[name]
    from dryconv.case import command as run_case

    assert (
        run_case.main(
            args
            + [
                "--N=300",
                "--strain=0.6",
                # 1 strain: after 0.5 the 300-grain cell was still dilating (H drifted by
                # 2.0-2.5 % over the short run once the servo lost the images' damping)
                "--warmup-strain=1",
                "--energy-budget",
                "--cases-dir",
                str(tmp_path),
                "--name",
                name,
            ]
        )
        == 0
    )
    failures, seen = check(tmp_path / name)
    assert not failures, (failures, seen)
    assert seen["lost_atoms"] == 0 and seen["finite"]
    assert seen["heat_budget_error"] < soak.BUDGET_MAX
    assert seen["energy_closure"] < energy_budget.TOLERANCE
