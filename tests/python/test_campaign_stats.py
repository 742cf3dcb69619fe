"""The campaign's statistics on data whose answer is known: a controller whose error is
clearly smaller on every plant is "better" at 95 %; two that differ by noise alone are "not
distinguishable" with an estimate of the plants needed; failed runs lose the win rate;
identical ground and space rankings give a Kendall tau of 1 and a shuffled one less."""

import numpy as np

from zerog.campaign import stats
from zerog.campaign.scenarios import FAMILIES, draw_plant
from zerog.campaign.tuning import phase_margin


def values(**series):
    return {c: dict(enumerate(v)) for c, v in series.items()}


def test_a_clearly_better_controller_is_better_with_95_percent_confidence():
    rng = np.random.default_rng(1)
    base = np.exp(rng.normal(-4, 1, 25))
    p = stats.paired(values(a=base * 0.5 * np.exp(rng.normal(0, 0.05, 25)), b=base), "a", "b")
    assert p["verdict"] == "better" and p["win_rate"] == 1.0
    assert p["ci"][0] < 0.5 < p["ci"][1] < 1
    assert stats.paired(values(a=base * 2, b=base), "a", "b")["verdict"] == "worse"


def test_noise_alone_is_not_distinguishable_and_says_how_many_plants_would_resolve_it():
    rng = np.random.default_rng(2)
    base = np.exp(rng.normal(-4, 1, 10))
    a = base * np.exp(rng.normal(0.02, 0.3, 10))
    p = stats.paired(values(a=a, b=base), "a", "b")
    assert p["verdict"] == "not distinguishable"
    d = np.log(a / base)
    expected = int(np.ceil(((1.959964 + 0.841621) * d.std(ddof=1) / abs(d.mean())) ** 2))
    assert p["plants_needed"] == max(11, expected)


def test_a_failed_run_loses_the_win_rate_but_is_no_difference():
    p = stats.paired({"a": {0: 1.0, 1: None, 2: 1.0}, "b": {0: 2.0, 1: 1.0, 2: None}}, "a", "b")
    assert p["plants"] == 1 and p["failed_a"] == 1 and p["failed_b"] == 1
    assert p["win_rate"] == 2 / 3


def test_the_premise_counts_equal_rankings_and_kendall_tau():
    ground = values(a=[1, 1, 3], b=[2, 2, 2], c=[3, 3, 1])
    space = values(a=[1, 3, 3], b=[2, 2, 2], c=[3, 1, 1])
    p = stats.premise(ground, space, ["a", "b", "c"])
    assert p["plants"] == 3 and p["same_ranking"] == 2
    assert p["kendall_tau_min"] == -1.0 and abs(p["kendall_tau_mean"] - 1 / 3) < 1e-12


def test_draws_are_reproducible_and_in_their_ranges():
    from zerog.campaign.scenarios import Nominal

    nominal = Nominal("", None, None, ("l1", "l2"), (1.0, 1.0), (1.0, 1.0), (1.0, 1.0), (10.0, 10.0), 2**20, 1e-6, 250.0, 1, 1e-3, 5.0)
    for family in FAMILIES:
        for i in range(20):
            d = draw_plant(nominal, family, i, 3)
            assert d == draw_plant(nominal, family, i, 3)
            assert 0 <= d.payload_mass <= 5.0
            assert all(0.5 <= s <= 2.0 for s in d.dry_scale + d.viscous_scale)
            assert all(0.7 <= s <= 1.3 for s in d.armature_scale)
            assert all(0.9 <= s <= 1.1 for s in d.mass_scale + d.inertia_scale)
            assert 1 <= d.delay(nominal) <= 4 and 1 <= d.noise_scale <= 10
            assert nominal.encoder_counts // 16 <= d.encoder_counts(nominal) <= nominal.encoder_counts
    assert draw_plant(nominal, "payload", 0, 3) != draw_plant(nominal, "payload", 0, 4)


def test_the_phase_margin_of_pd_on_an_inertia_matches_the_closed_form():
    # PD with K_P = J w², K_D = 2 J w on J s² and no delay or filter: the crossover is at
    # w sqrt(2 + sqrt 5) and the margin atan(2 Ω_c / w).
    w, j = 30.0, 5.0
    margin = phase_margin("pd_plus", {"kp": [j * w * w], "kd": [2 * j * w]}, np.array([j]), 0, 1e-9, None)
    crossover = w * np.sqrt(2 + np.sqrt(5))
    assert abs(margin[0] - np.degrees(np.arctan(2 * crossover / w))) < 0.1


def test_a_negligible_difference_gives_no_plant_count():
    rng = np.random.default_rng(3)
    base = np.exp(rng.normal(-4, 1, 10))
    d = rng.normal(0, 0.3, 10)
    d -= d.mean() - 1e-5  # a mean difference far below its spread
    p = stats.paired(values(a=base * np.exp(d), b=base), "a", "b")
    assert p["verdict"] == "not distinguishable" and p["plants_needed"] is None and p["negligible"]


def test_the_reversed_comparison_is_the_comparison_made_the_other_way():
    rng = np.random.default_rng(4)
    base = np.exp(rng.normal(-4, 1, 12))
    v = values(a=base * np.exp(rng.normal(-0.2, 0.2, 12)), b=base)
    both = stats.all_pairs(v, ["a", "b"])
    direct = stats.paired(v, "b", "a")
    r = both["b|a"]
    assert r["verdict"] == direct["verdict"] == "worse"
    assert abs(r["ratio"] - direct["ratio"]) < 1e-12 and abs(r["win_rate"] - direct["win_rate"]) < 1e-12
    # BCa intervals of -d are those of d mirrored, up to the resampling.
    assert np.allclose(r["ci"], direct["ci"], rtol=0.02)
