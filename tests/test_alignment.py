"""Occurrences aligned to their key motion by subsequence DTW (keymotion.alignment)."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from keymotion import KeyMotionLearner
from keymotion.alignment import (
    align_spans,
    align_to_template,
    best_matches,
    key_motion_template,
    medoid,
    subsequence_dtw,
)
from keymotion.errors import InvalidInputError, InvalidTypeError
from keymotion.evaluation import dtw_distance

STEPS = ((1, 1), (2, 1), (1, 2))  # (template, series)


def brute_force_matching(template: np.ndarray, series: np.ndarray) -> np.ndarray:
    """Least cost per template frame over every warping path ending at each series frame.

    Every path starts at template frame 0 and any series frame, takes the steps
    above, and ends at the last template frame; its cost sums the distances of
    the cells it visits. Enumerated by depth-first search.
    """
    m, n = len(template), len(series)
    dist = np.linalg.norm(template[:, None, :] - series[None, :, :], axis=2)
    best = np.full(n, np.inf)

    def walk(i: int, j: int, cost: float) -> None:
        if i == m - 1:
            best[j] = min(best[j], cost)
            return
        for di, dj in STEPS:
            if i + di < m and j + dj < n:
                walk(i + di, j + dj, cost + dist[i + di, j + dj])

    for j0 in range(n):
        walk(0, j0, dist[0, j0])
    return best / m


def brute_force_from(template: np.ndarray, series: np.ndarray, j0: int, j_end: int) -> float:
    """Least cost per template frame of the paths from (0, j0) to (m - 1, j_end)."""
    m, n = len(template), len(series)
    dist = np.linalg.norm(template[:, None, :] - series[None, :, :], axis=2)
    best = np.inf
    stack = [(0, j0, dist[0, j0])]
    while stack:
        i, j, cost = stack.pop()
        if i == m - 1:
            if j == j_end:
                best = min(best, cost)
            continue
        for di, dj in STEPS:
            if i + di < m and j + dj < n:
                stack.append((i + di, j + dj, cost + dist[i + di, j + dj]))
    return best / m


@settings(max_examples=40, deadline=None)
@given(
    m=st.integers(1, 4),
    n=st.integers(1, 8),
    d=st.integers(1, 2),
    seed=st.integers(0, 10_000),
)
def test_matching_function_is_the_least_cost_over_every_warping_path(m, n, d, seed):
    rng = np.random.default_rng(seed)
    template = rng.normal(size=(m, d))
    series = rng.normal(size=(n, d))
    cost, start = subsequence_dtw(template, series)
    expected = brute_force_matching(template, series)
    assert cost.shape == start.shape == (n,)
    np.testing.assert_allclose(cost, expected, rtol=1e-12)
    for j in np.flatnonzero(np.isfinite(cost)):
        # the start it reports is where such a cheapest path begins
        assert 0 <= start[j] <= j
        assert brute_force_from(template, series, int(start[j]), int(j)) == pytest.approx(
            cost[j], rel=1e-12
        )


def test_a_template_is_found_whatever_the_pauses_inside_it():
    template = np.array([[0.0], [1.0], [2.0], [3.0]])
    # the template drawn with a pause at 1 and 2 (each held three frames), between rests
    series = np.array([[9.0], [9.0], [0.0], [1.0], [1.0], [1.0], [2.0], [2.0], [3.0], [9.0]])
    cost, start = subsequence_dtw(template, series)
    assert cost.min() == 0.0
    end = int(np.argmin(cost))
    assert (int(start[end]), end + 1) == (2, 9)
    # a single-frame template is the distance to each frame
    cost, start = subsequence_dtw([[1.0, 1.0]], [[1.0, 1.0], [4.0, 5.0]])
    np.testing.assert_allclose(cost, [0.0, 5.0])
    assert start.tolist() == [0, 1]


def greedy_reference(cost, start):
    """Cheapest first (ties: earlier end), skipping any that overlaps one taken."""
    taken: list[tuple[int, int]] = []
    for e in sorted(range(len(cost)), key=lambda j: (cost[j], j)):
        if not np.isfinite(cost[e]):
            continue
        a, b = int(start[e]), e + 1
        if all(b <= p or q <= a for p, q in taken):
            taken.append((a, b))
    return taken


@settings(max_examples=60, deadline=None)
@given(
    costs=st.lists(
        st.one_of(st.floats(0, 10, allow_nan=False), st.just(np.inf), st.sampled_from([1.0, 2.0])),
        min_size=1,
        max_size=25,
    ),
    data=st.data(),
)
def test_best_matches_take_the_cheapest_free_match_first(costs, data):
    start = [data.draw(st.integers(0, j)) for j in range(len(costs))]
    got = best_matches(costs, start)
    assert got == greedy_reference(costs, start)
    # none overlap, and every finite match left out overlaps one that costs no more
    for (a, b), (p, q) in itertools.combinations(got, 2):
        assert b <= p or q <= a
    cost_of = {(int(start[j]), j + 1): costs[j] for j in range(len(costs))}
    for j, c in enumerate(costs):
        span = (start[j], j + 1)
        if np.isfinite(c) and span not in got:
            assert any(min(span[1], q) > max(span[0], p) and cost_of[(p, q)] <= c for p, q in got)


def test_best_matches_refuse_inconsistent_input():
    with pytest.raises(InvalidInputError, match="one length"):
        best_matches([0.0, 1.0], [0])
    with pytest.raises(InvalidInputError, match="0 .. j"):
        best_matches([0.0, 1.0], [0, 2])


def test_medoid_has_the_least_summed_distance():
    rng = np.random.default_rng(3)
    segments = [rng.normal(size=(int(rng.integers(3, 9)), 2)) for _ in range(6)]
    sums = [sum(dtw_distance(a, b) for b in segments) for a in segments]
    assert medoid(segments) == int(np.argmin(sums))
    assert medoid([[[0.0]], [[0.0]], [[1.0]]]) == 0  # ties go to the first
    with pytest.raises(InvalidInputError, match="segments is empty"):
        medoid([])


def stroke(n: int) -> np.ndarray:
    """Half of a motion: 0 -> 10 along x, then along y (n frames each)."""
    t = np.linspace(0.0, 1.0, n)
    return np.vstack([np.c_[10 * t, 0 * t], np.c_[10 + 0 * t, 10 * t]])


def planted(rng: np.random.Generator, n_sessions: int = 3, per_session: int = 4):
    """Sessions of rests and a two-part motion (out, then back), paused at random inside.

    Returns the sessions and each repetition's (session, start, stop, middle):
    ``middle`` is where its second half starts.
    """
    sessions, truth = [], []
    for s in range(n_sessions):
        parts = [np.zeros((int(rng.integers(8, 15)), 2))]
        t = len(parts[0])
        for _ in range(per_session):
            out = stroke(int(rng.integers(5, 8)))
            back = stroke(int(rng.integers(5, 8)))[::-1]
            pause = np.repeat(out[-1:], int(rng.integers(0, 5)), axis=0)
            rest = np.zeros((int(rng.integers(8, 15)), 2))
            rep = np.vstack([out, pause, back])
            truth.append((s, t, t + len(rep), t + len(out) + len(pause)))
            parts += [rep, rest]
            t += len(rep) + len(rest)
        X = np.vstack(parts) + rng.normal(scale=0.05, size=(t, 2))
        sessions.append(X)
    return sessions, truth


def test_half_motions_grow_to_the_whole_and_nothing_is_lost():
    rng = np.random.default_rng(0)
    sessions, truth = planted(rng)
    # the letters found the whole motion twice, and only its first half elsewhere
    whole = [(s, a, b) for s, a, b, _ in truth[:2] + truth[4:6] + truth[8:10]]
    halves = [(s, a, mid) for s, a, b, mid in truth[2:4] + truth[6:8] + truth[10:]]
    given_spans = sorted(whole + halves)
    aligned = align_spans(sessions, {"k": given_spans})["k"]
    assert len(aligned) == len(truth)
    for (s, a, b, _), (d, p, q) in zip(truth, aligned, strict=True):
        assert d == s and abs(p - a) <= 2 and abs(q - b) <= 2  # the whole repetition
    # by hand: every span lies under an aligned one, and none got shorter
    for d, a, b in given_spans:
        under = [(p, q) for s, p, q in aligned if s == d and min(b, q) > max(a, p)]
        assert under and all(q - p >= b - a for p, q in under)


def test_unanchored_matches_are_not_occurrences_and_no_span_shrinks():
    rng = np.random.default_rng(1)
    sessions, truth = planted(rng, n_sessions=2)
    # only the first session holds occurrences: the second session's repetitions,
    # however alike, are not the letters' and are not added
    given_spans = [(s, a, b) for s, a, b, _ in truth if s == 0]
    aligned = align_spans(sessions, {"k": given_spans})["k"]
    assert {d for d, _, _ in aligned} == {0}
    # an occurrence longer than any match of the template stays as it is
    long_span = (1, 0, len(sessions[1]))
    template = key_motion_template(sessions, given_spans)
    assert align_to_template(template, sessions, [long_span]) == [long_span]
    # fewer than two occurrences: nothing to compare, returned sorted as given
    assert key_motion_template(sessions, given_spans[:1]) is None
    assert align_spans(sessions, {"k": given_spans[:1]}) == {"k": given_spans[:1]}


def test_alignment_is_deterministic_and_ignores_the_order_of_the_spans():
    rng = np.random.default_rng(2)
    sessions, truth = planted(rng)
    spans = [(s, a, mid) for s, a, _, mid in truth]
    first = align_spans(sessions, {"k": spans})
    assert align_spans(sessions, {"k": spans[::-1]}) == first
    assert align_spans([x.copy() for x in sessions], {"k": list(spans)}) == first


def test_bad_spans_and_sessions_are_refused():
    rng = np.random.default_rng(0)
    sessions, truth = planted(rng, n_sessions=1)
    with pytest.raises(InvalidInputError, match=r"\(0, 5, 999\), which is not inside"):
        align_spans(sessions, {"k": [(0, 5, 999), (0, 1, 4)]})
    with pytest.raises(InvalidInputError, match=r"\(3, 0, 4\), which is not inside the 1"):
        align_spans(sessions, {"k": [(3, 0, 4)]})
    with pytest.raises(InvalidInputError, match="pass a list of recordings"):
        align_spans(sessions[0], {"k": [(0, 0, 4)]})
    with pytest.raises(InvalidInputError, match="different numbers of channels"):
        align_spans([sessions[0], sessions[0][:, :1]], {"k": [(0, 0, 4)]})
    with pytest.raises(InvalidInputError, match="contains NaN"):
        align_spans([np.full((5, 2), np.nan)], {"k": [(0, 0, 4)]})
    with pytest.raises(InvalidInputError, match="template has 3 channels"):
        align_to_template(np.zeros((4, 3)), sessions, [(0, 0, 4)])
    with pytest.raises(InvalidInputError, match="template has 1 channels and series has 2"):
        subsequence_dtw(np.zeros((4, 1)), sessions[0])


@pytest.fixture(scope="module")
def held_out():
    from keymotion.tutor import SimulatedTutor, held_out_vocabulary

    tutor = SimulatedTutor(vocabulary=held_out_vocabulary())
    return [r.X for r in tutor.record_sessions(np.random.default_rng(0), n_per_topic=3)]


def test_the_learner_aligns_only_the_occurrences(held_out, assert_recognizes_training):
    kwargs = dict(random_state=0, n_init=1, perform="rollout", bouts=False)  # alignment alone
    plain = KeyMotionLearner.from_method("keymotion-positions", **kwargs, align=False)
    plain.fit(held_out)
    aligned = KeyMotionLearner.from_method("keymotion-positions", **kwargs, align=True)
    aligned.fit(held_out)
    assert aligned.align and not plain.align and plain.templates_ == {}
    assert aligned.keywords_ == plain.keywords_ and aligned.variants_ == plain.variants_
    for kw in aligned.keywords_:
        np.testing.assert_array_equal(aligned.motion(kw).trajectory, plain.motion(kw).trajectory)
    moved = 0
    for kw, occ in aligned.occurrences_.items():
        spans = [(o.session, o.start, o.stop) for o in plain.occurrences_[kw]]
        if kw in aligned.templates_:
            expected = align_to_template(aligned.templates_[kw], held_out, spans)
            assert aligned.templates_[kw].shape[1] == 3
        else:
            expected = spans
        assert [(o.session, o.start, o.stop) for o in occ] == expected
        assert all(o.keyword == kw for o in occ)
        moved += expected != spans
    assert moved, "alignment should move some occurrences here"
    # recognising a training session gives its aligned training occurrences
    assert_recognizes_training(aligned, held_out)


def test_aligned_learner_round_trips_and_forged_templates_are_refused(
    tmp_path, held_out, forge_model
):
    from keymotion.io import ModelFileError, load_model, save_learner

    a = KeyMotionLearner.from_method("keymotion-positions", random_state=0, n_init=1, align=True)
    a.fit(held_out)
    save_learner(a, tmp_path / "m", data=held_out)
    b = load_model(tmp_path / "m").learner
    assert b.align and b.occurrences_ == a.occurrences_
    assert set(b.templates_) == set(a.templates_)
    for kw in a.templates_:
        np.testing.assert_array_equal(b.templates_[kw], a.templates_[kw])
    assert [b.recognize(x) for x in held_out[:2]] == [a.recognize(x) for x in held_out[:2]]
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    assert meta["learner"]["align"] is True

    def away(arrays):  # an occurrence moved off the session
        arrays["occ_spans"][0] = (arrays["occ_spans"][0][0], 10**6, 10**6 + 5)

    forge_model(tmp_path / "m", away)
    with pytest.raises(ModelFileError, match="occurrence of .* lies outside its session or away"):
        load_model(tmp_path / "m")
    save_learner(a, tmp_path / "m2", data=held_out)

    def no_templates(arrays):
        del arrays["tpl"], arrays["tpl_offsets"]

    forge_model(tmp_path / "m2", no_templates)
    with pytest.raises(ModelFileError, match="templates"):
        load_model(tmp_path / "m2")


def test_align_must_be_a_bool(held_out):
    with pytest.raises(InvalidTypeError, match="align must be True or False, got 'yes'"):
        KeyMotionLearner(align="yes").fit(held_out[:2])
