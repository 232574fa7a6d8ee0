"""Keyword-selection filter and response table on hand-made cases (SPEC R2-R4)."""

from __future__ import annotations

import pytest

from keymotion.errors import InvalidInputError
from keymotion.reactions import (
    Baseline,
    BetaBernoulliRule,
    Evidence,
    MajorityRule,
    Trial,
    collect_evidence,
    response_table,
    select_keywords,
)

UD, SQ, X, Y = (7, 9, 4, 3), (7, 9, 0, 5, 3, 0, 7), (3, 0, 7), (0, 7, 9, 0, 5)
R = (5, 2, 8)


def trials(action, recognised_lists):
    return [Trial(action, tuple(r)) for r in recognised_lists]


def test_majority_rule_needs_more_than_half():
    ts = (
        trials(UD, [[UD], [UD, X], [UD], [], []])  # 3 of 5: kept
        + trials(SQ, [[UD], [UD], [], [], []])  # 2 of 5: dropped
        + trials(X, [[], [], [], [], []])
    )
    ev = collect_evidence(ts)
    assert ev[UD] == Evidence(UD, 5, 3, {UD: 3, X: 1})
    assert ev[SQ].n_positive == 2 and ev[X].n_positive == 0
    kept, dropped = select_keywords(ev)
    assert kept == (UD,)
    assert dropped == (SQ, X)
    assert select_keywords(ev, MajorityRule(0.3))[0] == (UD, SQ)


def test_recognising_the_same_keyword_twice_counts_once_per_trial():
    ev = collect_evidence([Trial(UD, (UD, UD, X)), Trial(UD, (X,))])
    assert ev[UD].responses == {X: 2, UD: 1}


def test_response_table_argmax_and_ties_to_smallest_tuple():
    ev = collect_evidence(
        trials(SQ, [[UD], [UD, Y], [Y], [UD]])  # UD 3, Y 2 -> UD
        + trials(UD, [[Y], [X]])  # tie 1-1 -> smallest tuple (0, 7, 9, 0, 5)
        + trials(X, [[], []])
    )
    table = response_table(ev)
    assert table == {SQ: UD, UD: Y}
    assert response_table(ev, actions=[SQ]) == {SQ: UD}
    assert min(X, Y) == Y


def test_response_table_with_a_baseline_picks_the_most_contingent_reaction():
    # SQ draws UD in 3 of 4 trials and Y ("rest") in 4 of 4; Y is in 9 of 10 idle windows.
    ev = collect_evidence(trials(SQ, [[UD, Y], [UD, Y], [Y], [UD, Y]]) + trials(UD, [[Y], []]))
    assert response_table(ev) == {SQ: Y, UD: Y}  # SPEC R4: the most frequent
    idle = Baseline.from_windows([[Y]] * 9 + [[]])
    # Excess over idle: UD 0.75 - 0 beats Y 1.0 - 0.9; after UD, Y (0.5) is below idle.
    assert response_table(ev, baseline=idle) == {SQ: UD}
    assert response_table(ev, baseline=Baseline.from_windows([])) == response_table(ev)


def test_beta_bernoulli_rule():
    rule = BetaBernoulliRule(rate=0.5, credibility=0.8)
    three, four = Evidence(UD, 5, 3), Evidence(UD, 5, 4)
    assert rule.posterior_probability(three) == pytest.approx(0.65625)  # Beta(4, 3) sf(0.5)
    assert rule.posterior_probability(four) == pytest.approx(0.890625)  # Beta(5, 2) sf(0.5)
    assert not rule.keep(three) and rule.keep(four)
    assert MajorityRule().keep(three)
    with pytest.raises(InvalidInputError, match="credibility"):
        BetaBernoulliRule(credibility=1.0)
    with pytest.raises(InvalidInputError, match="threshold"):
        MajorityRule(1.5)


def test_contingency_rule_discounts_what_appears_without_demonstration():
    from keymotion.reactions import Baseline, ContingencyRule

    # Y is "recognised" in plain rest half of the time: drawing it proves nothing.
    baseline = Baseline.from_windows([[Y], [], [Y], [], [Y], [], [Y], [], [Y], []])
    assert (baseline.n_windows, baseline.n_positive, baseline.counts) == (10, 5, {Y: 5})
    ev = collect_evidence(trials(UD, [[UD], [UD], [UD, Y], [UD], []]) + trials(X, [[Y]] * 4 + [[]]))
    rule = ContingencyRule(alpha=0.05)
    p = rule.p_values(ev[UD], baseline)
    # 4 of 5 after UD against 0 of 10 at baseline: Fisher one-sided p = C(10,1)... exact value:
    from scipy.stats import fisher_exact

    assert p[UD] == pytest.approx(fisher_exact([[4, 1], [0, 10]], alternative="greater").pvalue)
    assert p[UD] < 0.05 and p[Y] > 0.5
    kept, dropped = select_keywords(ev, rule, baseline)
    assert kept == (UD,) and dropped == (X,)  # X draws Y 4/5, but Y is common at baseline...
    # ...while the paper's rule keeps both.
    assert select_keywords(ev)[0] == (UD, X)
    with pytest.raises(InvalidInputError, match="baseline"):
        rule.keep(ev[UD])


def test_contingency_rule_needs_a_response_specific_to_the_action():
    from scipy.stats import fisher_exact

    from keymotion.reactions import Baseline, ContingencyRule

    # R is recognised after every demonstration but never when the person is idle
    # (a posture taken after any demonstration); UD is answered by UD only.
    baseline = Baseline.from_windows([[]] * 10)
    ev = collect_evidence(
        trials(UD, [[UD, R], [UD, R], [UD, R], [UD, R], [UD]])
        + trials(X, [[R]] * 4 + [[]])
        + trials(SQ, [[R]] * 4 + [[]])
    )
    idle_only = ContingencyRule()
    assert idle_only.against == "idle"
    assert select_keywords(ev, idle_only, baseline)[0] == (UD, X, SQ)  # R beats idle everywhere
    rule = ContingencyRule(against="idle+others")
    kept, dropped = select_keywords(ev, rule, baseline)
    assert kept == (UD,) and dropped == (X, SQ)
    others = rule.p_values_others(ev[X], [ev[UD], ev[SQ]])
    # R after X (4/5) against R after UD and SQ pooled (8/10)
    assert others[R] == pytest.approx(fisher_exact([[4, 1], [8, 2]], alternative="greater").pvalue)
    assert rule.p_values_others(ev[UD], [ev[X], ev[SQ]])[UD] < 0.05
    # with one keyword demonstrated there are no others: the idle test alone
    assert rule.keep(ev[X], baseline) and rule.keep(ev[X], baseline, others=[ev[X]])
    with pytest.raises(InvalidInputError, match="against must be 'idle' or 'idle\\+others'"):
        ContingencyRule(against="others")


def _inside_by_brute_force(short, long):
    return len(long) > len(short) and any(
        tuple(long[i : i + len(short)]) == tuple(short) for i in range(len(long))
    )


def test_performed_keywords_are_the_recognised_and_those_inside_them():
    from itertools import product

    from keymotion.reactions import performed_keywords

    keywords = [(2, 0), (1, 0), (0, 2, 0), (1, 0, 2, 0, 2, 0), (0, 3), (2,)]
    for recognised in product([(), ((1, 0, 2, 0, 2, 0),), ((0, 2, 0), (0, 3)), ((2, 0), (2, 0))],
                              repeat=2):  # fmt: skip
        rec = [r for group in recognised for r in group]
        got = performed_keywords(rec, keywords)
        seen = list(dict.fromkeys(rec))
        expected = seen + [
            k for k in keywords if k not in seen and any(_inside_by_brute_force(k, r) for r in seen)
        ]
        assert got == tuple(expected)
    assert performed_keywords([], keywords) == ()


def test_an_answer_read_in_two_spellings_counts_for_the_one_inside_both():
    from keymotion.reactions import ContingencyRule

    half, whole, rest = (2, 0), (1, 0, 2, 0, 2, 0), (1, 0)
    keywords = [whole, half, rest]
    # After the demonstration the person answers every time, read as the half in 3 trials
    # and as the whole in 2; at baseline the half once, the rest (inside the whole) always.
    answers = [[half, rest], [whole], [half, rest], [whole], [half, rest]]
    idle = [[rest]] * 9 + [[half, rest]]
    ev = collect_evidence(trials(UD, answers))
    inside = collect_evidence(trials(UD, answers), keywords)
    assert ev[UD].responses == {rest: 3, half: 3, whole: 2}
    assert inside[UD].responses == {half: 5, rest: 5, whole: 2}  # the whole performs both
    assert inside[UD].n_positive == ev[UD].n_positive == 5
    base, base_inside = Baseline.from_windows(idle), Baseline.from_windows(idle, keywords)
    assert base.counts == base_inside.counts == {rest: 10, half: 1}
    rule = ContingencyRule()
    assert not rule.keep(ev[UD], base)  # 3 of 5 against 1 of 10: p 0.08
    assert rule.keep(inside[UD], base_inside)  # 5 of 5 against 1 of 10: p 0.002
    assert ContingencyRule(inside=False).inside is False
    with pytest.raises(InvalidInputError, match="inside must be True or False"):
        ContingencyRule(inside="yes")  # type: ignore[arg-type]
