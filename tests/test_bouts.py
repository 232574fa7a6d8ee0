"""Occurrences extended to their movement, rest to rest (``bouts=True``)."""

from __future__ import annotations

import numpy as np
import pytest

from keymotion import KeyMotionLearner
from keymotion.errors import InvalidInputError, InvalidTypeError
from keymotion.movement import movement_bout, still_frames
from keymotion.pipeline import bout_occurrences


def _runs(still):
    """Maximal still runs [a, b), by a plain loop (the reference)."""
    runs, a = [], None
    for i, s in enumerate([*still, False]):
        if s and a is None:
            a = i
        elif not s and a is not None:
            runs.append((a, i))
            a = None
    return runs


def _reference_bout(speed, start, stop, fraction, rest, floor=0.0):
    thr = max(fraction * speed[start:stop].max(), floor)
    rests = [r for r in _runs(still_frames(speed, thr).tolist()) if r[1] - r[0] >= rest]
    before = [r for r in rests if r[0] < start]
    after = [r for r in rests if r[1] > stop]
    a = min(start, before[-1][1]) if before else start
    b = max(stop, after[0][0]) if after else stop
    return a, b


def test_a_bout_runs_from_the_rest_before_to_the_rest_after():
    # rest, a movement with a 1-frame pause, rest, a second movement, rest
    v = np.array([0, 0, 0, 4, 3, 0, 5, 4, 0, 0, 0, 3, 3, 0, 0, 0], dtype=float)
    assert movement_bout(v, 6, 8, 0.1, rest=2) == (3, 8)  # the pause at 5 is crossed
    assert movement_bout(v, 3, 5, 0.1, rest=2) == (3, 8)
    assert movement_bout(v, 6, 8, 0.1, rest=1) == (6, 8)  # a 1-frame rest bounds it
    assert movement_bout(v, 11, 13, 0.1, rest=2) == (11, 13)  # already whole
    assert movement_bout(v, 6, 8, 0.1, rest=4) == (6, 8)  # no rest of 4 frames anywhere
    w = np.array([0, 0, 0, 0, 4, 0, 0, 0, 3, 0, 0, 0, 0], dtype=float)
    assert movement_bout(w, 8, 9, 0.1, rest=4) == (4, 9)  # the 3-frame still is a pause
    assert movement_bout(w, 8, 9, 0.1, rest=3) == (8, 9)  # and here a rest
    assert movement_bout(np.zeros(6), 2, 4, 0.1, rest=2) == (2, 4)  # nothing moves
    # a noisy rest between two movements is a rest only above the noise floor
    n = np.array([0, 0, 0, 0, 4, 5, 4, 0.3, 1.2, 0.3, 1.2, 0.3, 5, 4, 0, 0, 0, 0])
    assert movement_bout(n, 12, 14, 0.1, rest=3) == (4, 14)  # runs over the first movement
    assert movement_bout(n, 12, 14, 0.1, rest=3, floor=1.5) == (12, 14)


def test_movement_bout_matches_a_plain_reference_on_random_speeds():
    rng = np.random.default_rng(0)
    for _ in range(300):
        n = int(rng.integers(8, 60))
        v = np.where(rng.random(n) < 0.45, 0.0, rng.gamma(2.0, 1.0, n))
        start = int(rng.integers(0, n - 1))
        stop = int(rng.integers(start + 1, n + 1))
        if not v[start:stop].max() > 0:
            continue
        rest = int(rng.integers(1, 5))
        floor = float(rng.choice([0.0, 0.5, 1.5]))
        assert movement_bout(v, start, stop, 0.2, rest, floor=floor) == _reference_bout(
            v, start, stop, 0.2, rest, floor
        )
        got = movement_bout(v, start, stop, 0.2, rest)
        assert got == _reference_bout(v, start, stop, 0.2, rest)
        a, b = got
        assert a <= start and b >= stop
        runs = _runs(still_frames(v, 0.2 * v[start:stop].max()).tolist())
        # no rest lies between the bout's start and the occurrence, nor after it up to the end
        assert not [r for r in runs if r[1] - r[0] >= rest and a <= r[0] and r[1] <= start]
        assert not [r for r in runs if r[1] - r[0] >= rest and stop <= r[0] and r[1] <= b]


def test_bouts_of_one_movement_merge():
    from keymotion.pipeline import Occurrence

    v = np.array([0, 0, 0, 4, 3, 0, 5, 4, 0, 0, 0, 3, 3, 0, 0, 0], dtype=float)
    occ = {(1, 2): [Occurrence(0, 3, 5, (1, 2)), Occurrence(0, 6, 8, (1, 2))]}
    assert bout_occurrences(occ, [v], 0.1, 2) == {(1, 2): [Occurrence(0, 3, 8, (1, 2))]}


@pytest.fixture(scope="module")
def fourth():
    from keymotion.tutor import SimulatedTutor, fourth_vocabulary

    tutor = SimulatedTutor(vocabulary=fourth_vocabulary())
    return [r.X for r in tutor.record_sessions(np.random.default_rng(0), n_per_topic=3)]


def test_the_learner_extends_its_occurrences_to_whole_movements(
    fourth, tmp_path, assert_recognizes_training
):
    from keymotion.io import load_model, save_learner

    kwargs = dict(random_state=0, n_init=1)
    plain = KeyMotionLearner.from_method("keymotion-positions", **kwargs).fit(fourth)
    whole = KeyMotionLearner.from_method("keymotion-positions", **kwargs, bouts=True).fit(fourth)
    assert whole.bouts and not plain.bouts
    assert whole.keywords_ == plain.keywords_ and whole.split_rest_ == plain.split_rest_
    grew = 0
    for kw, occ in whole.occurrences_.items():
        spans = [(o.session, o.start, o.stop) for o in occ]
        assert spans == sorted(spans) and all(o.keyword == kw for o in occ)
        assert all(  # disjoint within a keyword
            (d, b) <= (e, a) for (d, _, b), (e, a, _) in zip(spans, spans[1:], strict=False)
        )
        for o in plain.occurrences_[kw]:  # every occurrence lies inside one bout
            inside = [s for s in spans if s[0] == o.session and s[1] <= o.start and o.stop <= s[2]]
            assert len(inside) == 1
        grew += len(spans) < len(plain.occurrences_[kw]) or spans != [
            (o.session, o.start, o.stop) for o in plain.occurrences_[kw]
        ]
    assert grew, "some occurrence should grow to its movement here"
    assert_recognizes_training(whole, fourth)
    save_learner(whole, tmp_path / "m", data=fourth)
    back = load_model(tmp_path / "m").learner
    assert back.bouts and back.occurrences_ == whole.occurrences_


def test_bouts_need_a_rest_and_a_bool(fourth):
    with pytest.raises(InvalidTypeError, match="bouts must be True or False, got 'yes'"):
        KeyMotionLearner(bouts="yes").fit(fourth[:2])
    with pytest.raises(InvalidInputError, match="bouts=True needs trim and a rest"):
        KeyMotionLearner(bouts=True, trim=0.05, join_repeats=True).fit(fourth[:2])
    untrimmed = dict(trim=None, join_repeats=False, joined_motions=False, bouts=True)
    with pytest.raises(InvalidInputError, match="--no-bouts"):
        KeyMotionLearner.from_method("keymotion-positions", **untrimmed).fit(fourth[:2])
