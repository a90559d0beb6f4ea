"""The closure that decides whether a case's energy budget is healthy
(dryconv/read/energy_budget.part_closure), on budgets built by hand: the largest |residual|
over the part's whole work, and each condition of health on its own."""

import numpy as np
import pytest

from dryconv.read.energy_budget import FORCE_TOL, NEEDED, TOLERANCE, part_closure


def budget(residual, w_in, **overrides):
    rows = len(w_in)
    out = {name: np.zeros(rows) for name in NEEDED}
    out.update(
        step=np.arange(rows),
        residual=np.asarray(residual, float),
        W_in=np.asarray(w_in, float),
        torques=np.ones(rows),
    )
    out.update({k: np.asarray(v, float) for k, v in overrides.items()})
    return out


def test_the_worst_residual_over_the_whole_parts_work():
    # an early residual large against the early work, small against the part's
    c = part_closure(budget([2e-3, 1e-4, -5e-4], [1.0, 50.0, 100.0]))
    assert c["closure"] == pytest.approx(2e-3 / 100.0)
    assert c["healthy"] and c["last"]["W_in"] == 100.0
    assert part_closure(budget([0.0, 0.0], [-4.0, -8.0]))["closure"] == 0.0


def test_each_condition_of_health():
    w = [10.0, 20.0]
    assert not part_closure(budget([0.0, 2 * TOLERANCE * 20.0], w))["healthy"]
    assert not part_closure(budget([0.0, 0.0], w, force_err=[0.0, 10 * FORCE_TOL]))["healthy"]
    assert not part_closure(budget([0.0, 0.0], w, spring_err=[10 * FORCE_TOL, 0.0]))["healthy"]
    # a fix contact/torques whose vector lacks the torque terms: the budget misses them
    assert not part_closure(budget([0.0, 0.0], w, torques=[-1.0, -1.0]))["healthy"]
    assert part_closure(budget([0.0, 0.0], w, torques=[0.0, 0.0]))["healthy"]


def test_without_work_only_an_empty_budget_closes():
    assert part_closure(budget([0.0, 0.0], [0.0, 0.0]))["closure"] == 0.0
    off = part_closure(budget([0.0, 1e-12], [0.0, 0.0]))
    assert off["closure"] == float("inf") and not off["healthy"]
