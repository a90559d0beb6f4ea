"""Case names: readable for many thermal numbers, distinct for every knob that is not at its
default."""

from dryconv.case.args import parse
from dryconv.core.naming import case_name, compact, same_parameters

CAMPAIGN_TAU = "1e-2 3e-2 1e-1 3e-1 1 3 10 30 100 300 1e3 3e3 1e4 3e4 1e5"


def name(*args):
    case, opts, _, _ = parse(["--I=1e-2", *args])
    return case_name(case, opts)


def test_many_thermal_numbers_are_named_by_their_range_and_count():
    assert (
        name(f"--tau={CAMPAIGN_TAU}")
        == "I0.01_tau0.01-1e5x15_kappa0.001_N2000_M0.1_rolling_twisting_seed1"
    )
    assert (
        name("--tau=1 100 1e4")
        == "I0.01_tau1-100-10000_kappa0.001_N2000_M0.1_rolling_twisting_seed1"
    )
    assert [compact(v) for v in (1e5, 0.01, 3e4, 1.0, 2.5e-7)] == [
        "1e5",
        "0.01",
        "3e4",
        "1",
        "2.5e-7",
    ]


def test_two_lists_of_one_range_and_count_share_a_name_but_not_their_parameters():
    a, b = parse(["--I=0.1", "--tau=1 2 3 100"]), parse(["--I=0.1", "--tau=1 5 7 100"])
    assert case_name(a[0], a[1]) == case_name(b[0], b[1])
    record = lambda p: dict(p[0].as_dict(), **p[1].as_dict())  # noqa: E731
    assert not same_parameters(record(a), record(b))  # the runner refuses to mix them


def test_every_model_knob_off_its_default_is_in_the_name():
    base = name()
    for args, suffix in (
        (["--aspect=2"], "_aspect2"),
        (["--restitution=0.5"], "_e0.5"),
        (["--rolling-friction=0.1"], "_mur0.1"),
    ):
        assert suffix in name(*args) and suffix not in base
