"""The accuracy study's report: its figure is drawn from the committed accuracy.csv alone, and
the words of its recommendation follow the numbers recommend() computed."""

import os

from dryconv.core.paths import FIGURES
from dryconv.studies.accuracy import plot, report


def test_the_figure_is_drawn_from_the_committed_table(tmp_path):
    table = plot.read_csv(os.path.join(FIGURES, "accuracy.csv"))
    assert {"mu", "nu", "q_cond(tau=1)", "Nu(tau=100)"} <= set(table)
    assert set(table["mu"]) == {0.01, 0.1}
    png = tmp_path / "accuracy.png"
    plot.plot(os.path.join(FIGURES, "accuracy.csv"), png)
    assert png.stat().st_size > 20000


def test_the_recommendation_states_what_recommend_found():
    rows = [
        dict(setting=10, wall=50.0, all_ok=True, none_bad=True, ratio=0.4, unresolved=0, bad=0),
        dict(setting=50, wall=30.0, all_ok=False, none_bad=True, ratio=1.3, unresolved=2, bad=0),
    ]
    text = report.recommended_text(
        {"stride": {"rows": rows, "best": rows[0]}, "dt": {"rows": rows, "best": None}}
    )
    assert "heat stride (--heat-every): 10 (inside everywhere; worst |sys| = 0.40" in text
    assert "time step (--steps-per-contact): no setting without a resolved error." in text
