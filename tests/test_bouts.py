"""Occurrences extended to their movement, rest to rest (``bouts=True``)."""

from __future__ import annotations

import numpy as np
import pytest

from keymotion import KeyMotionLearner
from keymotion.errors import InvalidInputError, InvalidTypeError
from keymotion.evaluation import dtw_distance
from keymotion.movement import movement_bout, still_frames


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


def _as_found(**settings) -> KeyMotionLearner:
    """``keymotion-positions`` without the noise floor under its states, the medoid performed.

    The cases these tests read (a merge, a split, a keyword of rest letters) were
    found with the method before the floor; with it (the default since
    2026-12-25) several of these sessions read cleanly enough not to show them.
    The shape checks compared with the recorded medoid then, not with the
    averaged exemplar (the default since 2026-12-25, fifth session), which moves
    the merges and splits these sessions show. And every occurrence was aligned to its
    key motion's trajectory first (``align``, a default until 2026-12-25, sixth session).
    """
    before = {"noise_floor": None, "average_exemplar": False, "align": True}
    return KeyMotionLearner.from_method("keymotion-positions", **{**before, **settings})


@pytest.fixture(scope="module")
def fourth():
    from keymotion.tutor import SimulatedTutor, fourth_vocabulary

    tutor = SimulatedTutor(vocabulary=fourth_vocabulary())
    return [r.X for r in tutor.record_sessions(np.random.default_rng(0), n_per_topic=3)]


def test_the_learner_extends_its_occurrences_to_whole_movements(
    fourth, tmp_path, assert_recognizes_training
):
    from keymotion.io import keywords_record, load_model, save_learner

    # the bouts as read and merged, nothing split (tests below)
    kwargs = dict(random_state=0, n_init=1, verify_shape=None, split_shapes=None)
    plain = _as_found(**kwargs, bouts=False).fit(fourth)
    whole = _as_found(**kwargs).fit(fourth)
    assert whole.bouts and not plain.bouts and whole.split_rest_ == plain.split_rest_
    assert plain.merged_ == {kw: (kw,) for kw in plain.keywords_}
    # every keyword is in exactly one key motion, which is one of the keywords
    members = [kw for group in whole.merged_.values() for kw in group]
    assert sorted(members) == sorted(plain.keywords_)
    assert tuple(whole.merged_) == whole.keywords_
    assert all(group[0] == kw for kw, group in whole.merged_.items())
    assert len(whole.keywords_) < len(plain.keywords_), "some keywords should merge here"
    grew = 0
    for kw, occ in whole.occurrences_.items():
        spans = [(o.session, o.start, o.stop) for o in occ]
        assert spans == sorted(spans) and all(o.keyword == kw for o in occ)
        assert all(  # disjoint within a key motion
            (d, b) <= (e, a) for (d, _, b), (e, a, _) in zip(spans, spans[1:], strict=False)
        )
        before = [o for member in whole.merged_[kw] for o in plain.occurrences_[member]]
        for o in before:  # every occurrence of its keywords lies inside one bout
            inside = [s for s in spans if s[0] == o.session and s[1] <= o.start and o.stop <= s[2]]
            assert len(inside) == 1
        grew += spans != sorted((o.session, o.start, o.stop) for o in before)
        spellings = whole.spellings(kw)
        assert spellings[0] == kw
        assert set(spellings) == {v for m in whole.merged_[kw] for v in plain.variants_[m]}
    assert grew, "some occurrence should grow to its movement here"
    merged = next(group[1] for group in whole.merged_.values() if len(group) > 1)
    with pytest.raises(InvalidInputError, match=r"is a spelling of the keyword .*\(bouts=True\)"):
        whole.motion(merged)
    record = keywords_record(whole)
    assert [r["letters"] for r in record["keywords"]] == [list(k) for k in whole.keywords_]
    assert [r["variants"] for r in record["keywords"]] == [
        [list(v) for v in whole.spellings(k)[1:]] for k in whole.keywords_
    ]
    assert_recognizes_training(whole, fourth)
    save_learner(whole, tmp_path / "m", data=fourth)
    back = load_model(tmp_path / "m").learner
    assert back.bouts and back.occurrences_ == whole.occurrences_
    assert back.merged_ == whole.merged_ and back.keywords_ == whole.keywords_
    assert back.templates_.keys() == whole.templates_.keys()
    assert_recognizes_training(back, fourth)


def test_bouts_need_a_rest_and_a_bool(fourth):
    with pytest.raises(InvalidTypeError, match="bouts must be True or False, got 'yes'"):
        KeyMotionLearner(bouts="yes").fit(fourth[:2])
    with pytest.raises(InvalidInputError, match="bouts=True needs trim and a rest"):
        KeyMotionLearner(bouts=True, trim=0.05, join_repeats=True).fit(fourth[:2])
    untrimmed = dict(trim=None, join_repeats=False, joined_motions=False, bouts=True)
    with pytest.raises(InvalidInputError, match="--no-bouts"):
        _as_found(**untrimmed).fit(fourth[:2])


def test_a_saved_merge_that_does_not_fit_is_refused(fourth, tmp_path, forge_model):
    from keymotion.io import ModelFileError, load_model, save_learner

    kwargs = dict(random_state=0, n_init=1, bouts=True)
    whole = _as_found(**kwargs).fit(fourth)
    motion_of = {g: i for i, kw in enumerate(whole.keywords_) for g in whole.merged_[kw]}
    into = np.array([motion_of[g] for g in whole.variants_])
    assert len(into) == len(whole.variants_) > len(whole.keywords_)
    folder = save_learner(whole, tmp_path / "m", data=fourth)
    for forged in (into[:-1], np.where(into == 0, 1, into), into + len(into)):
        forge_model(folder, lambda a, forged=forged: a.update(merged_into=forged))
        with pytest.raises(ModelFileError, match="not the extracted keywords grouped by"):
            load_model(folder)
    # a file written before the merge, when every keyword group was its own key motion
    forge_model(folder, lambda a: a.pop("merged_into"))
    with pytest.raises(ModelFileError, match="not the extracted keywords"):
        load_model(folder)


def test_the_learner_chooses_the_bouts_rest_and_keeps_it(fourth, tmp_path):
    import json

    from keymotion import pipeline
    from keymotion.io import ModelFileError, load_model, save_learner

    kwargs = dict(random_state=0, n_init=1)
    learner = _as_found(**kwargs).fit(fourth)
    assert learner.bout_rest_ >= learner.split_rest_ > 0
    assert learner.bout_rest_ == int(
        learner.bout_rest_curve_[np.nanargmin(learner.bout_rest_curve_[:, 1]), 0]
    )
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(pipeline, "BOUT_REST_CHOSEN", False)
        before = _as_found(**kwargs).fit(fourth)
    assert before.bout_rest_ == before.split_rest_ and before.bout_rest_curve_ is None
    fixed = _as_found(**kwargs, split_rest=12)
    fixed.fit(fourth)
    assert fixed.bout_rest_ == 12 and fixed.bout_rest_curve_ is None
    plain = _as_found(**kwargs, bouts=False).fit(fourth)
    assert plain.bout_rest_ == 0 and plain.bout_rest_curve_ is None

    folder = save_learner(learner, tmp_path / "m", data=fourth)
    back = load_model(folder).learner
    assert back.bout_rest_ == learner.bout_rest_
    np.testing.assert_array_equal(back.bout_rest_curve_, learner.bout_rest_curve_)
    path = folder / "model.json"
    meta = json.loads(path.read_text())
    for bad in (learner.split_rest_ - 1, "20", True):
        path.write_text(json.dumps({**meta, "fit": {**meta["fit"], "bout_rest": bad}}))
        with pytest.raises(ModelFileError, match=r"fit.bout_rest in model.json is"):
            load_model(folder)
    # a model saved before the bouts chose their own rest ended them at split_rest
    old = {k: v for k, v in meta["fit"].items() if k not in ("bout_rest", "bout_rest_curve")}
    path.write_text(json.dumps({**meta, "fit": old}))
    assert load_model(folder).learner.bout_rest_ == learner.split_rest_


def test_the_bouts_rest_is_no_shorter_than_the_gap_between_pauses_and_rests(fourth):
    from keymotion import pipeline, rests
    from keymotion.movement import movement_speed

    learner = _as_found(random_state=0, n_init=1)
    learner.fit(fourth)
    speeds = [movement_speed(X, learner.trim_window) for X in fourth]
    gap = rests.still_gap(speeds, learner.trim, learner.trim_floor_)
    assert 5 < gap < 40  # the tutor's pauses and rests, at 25 Hz
    assert learner.bout_rest_ >= max(gap, learner.split_rest_)
    assert learner.bout_rest_curve_[0, 0] == max(gap, learner.split_rest_)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(pipeline, "REST_FROM_STILLS", False)  # the method before
        before = _as_found(random_state=0, n_init=1)
        before.fit(fourth)
    assert before.bout_rest_curve_[0, 0] == before.split_rest_


def test_a_keyword_of_rest_letters_alone_is_no_key_motion(
    fourth, tmp_path, assert_recognizes_training
):
    from keymotion import pipeline
    from keymotion.io import ModelConstantsWarning, load_model, save_learner

    kwargs = dict(random_state=0, n_init=1)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(pipeline, "MOVING_KEYWORDS", False)  # the method before
        every = _as_found(**kwargs).fit(fourth)
        save_learner(every, tmp_path / "every")
    moving = _as_found(**kwargs).fit(fourth)
    rest = set(moving.rest_letters_)
    assert rest and moving.rest_letters_ == every.rest_letters_
    assert moving.documents_ == every.documents_
    resting = [kw for kw in every.variants_ if set(kw) <= rest]
    assert resting  # the extractor finds the person at rest, (1, 0) here
    # the same groups but those
    assert moving.variants_ == {kw: g for kw, g in every.variants_.items() if kw not in resting}
    assert not any(set(kw) <= rest for kw in moving.keywords_ + tuple(moving.movements_))
    for X in fourth[:6]:
        assert not any(set(o.keyword) <= rest for o in moving.recognize(X, members=True))
    assert any(set(o.keyword) <= rest for X in fourth for o in every.recognize(X))
    assert_recognizes_training(moving, fourth)
    save_learner(moving, tmp_path / "moving")
    back = load_model(tmp_path / "moving").learner
    assert back.variants_ == moving.variants_ and back.occurrences_ == moving.occurrences_
    # one learned before loads as it was learned, and says so
    with pytest.warns(ModelConstantsWarning, match="moving_keywords=False"):
        before = load_model(tmp_path / "every").learner
    assert before.variants_ == every.variants_ and before.keywords_ == every.keywords_


def test_the_learner_merges_key_motions_of_one_shape(fourth, tmp_path, assert_recognizes_training):
    from keymotion.io import load_model, save_learner

    kwargs = dict(random_state=0, n_init=1)
    plain = _as_found(**kwargs, merge_shapes=False)
    plain.fit(fourth)
    merged = _as_found(**kwargs).fit(fourth)
    assert merged.merge_shapes  # the method's default since 2026-12-24
    assert set(merged.keywords_) <= set(plain.keywords_)
    assert len(merged.keywords_) < len(plain.keywords_), "some key motions are one shape here"
    members = sorted(g for groups in merged.merged_.values() for g in groups)
    assert members == sorted(g for groups in plain.merged_.values() for g in groups)
    for kw, groups in merged.merged_.items():
        assert groups[0] == kw
        spans = {(o.session, o.start, o.stop) for o in merged.occurrences_[kw]}
        # it performs what it did before the merge, a movement inside one of its occurrences
        assert merged.motions_[kw].exemplar == plain.motions_[kw].exemplar
        s, a, b = merged.motions_[kw].exemplar
        assert any(s == s2 and a2 <= a and b <= b2 for s2, a2, b2 in spans)
        for g in groups:  # every movement of its keyword groups lies in one of its occurrences
            own = next(k for k, gs in plain.merged_.items() if g in gs)
            for o in plain.occurrences_[own]:
                assert any(s == o.session and a <= o.start and o.stop <= b for s, a, b in spans)
    assert merged.movements_ == plain.merged_
    assert_recognizes_training(merged, fourth)
    save_learner(merged, tmp_path / "m", data=fourth)
    back = load_model(tmp_path / "m").learner
    assert back.merge_shapes and back.merged_ == merged.merged_
    assert back.movements_ == merged.movements_
    assert back.occurrences_ == merged.occurrences_
    assert_recognizes_training(back, fourth)
    with pytest.raises(InvalidTypeError, match="merge_shapes must be True or False, got 1"):
        _as_found(merge_shapes=1).fit(fourth[:2])
    with pytest.raises(InvalidInputError, match="merge_shapes=True compares whole movements"):
        _as_found(merge_shapes=True, bouts=False).fit(fourth[:2])


def test_saved_movements_that_do_not_fit_are_refused(fourth, tmp_path, forge_model):
    from keymotion.io import ModelFileError, load_model, save_learner

    kwargs = dict(random_state=0, n_init=1, merge_shapes=True)
    merged = _as_found(**kwargs).fit(fourth)
    groups = list(merged.variants_)
    index = {g: i for i, g in enumerate(groups)}
    of = np.array([index[m] for g in groups for m, gs in merged.movements_.items() if g in gs])
    assert len(of) == len(groups) and len(set(of)) > len(merged.keywords_)
    folder = save_learner(merged, tmp_path / "m", data=fourth)
    assert (load_model(folder).learner.movements_) == merged.movements_
    other = next(i for i, g in enumerate(groups) if g in merged.keywords_ and of[i] != of[0])
    for forged in (of[:-1], of + len(of), np.where(of == of[0], other, of)):
        forge_model(folder, lambda a, forged=forged: a.update(movement_of=forged))
        with pytest.raises(ModelFileError, match="movement_of does not group the keyword groups"):
            load_model(folder)
    # a file saved before (or without merge_shapes): the movements are the key motions
    forge_model(folder, lambda a: a.pop("movement_of"))
    assert load_model(folder).learner.movements_ == merged.merged_


def test_members_are_read_on_their_own_where_their_movements_are(fourth):
    from keymotion.interaction import _key_motion, recognize_reaction

    # read from the letters alone: with verify_shape a member is checked against the shape
    # it was merged into, and without the merge against its own
    kwargs = dict(random_state=0, n_init=1, verify_shape=None)
    plain = _as_found(**kwargs, merge_shapes=False)
    plain.fit(fourth)
    merged = _as_found(**kwargs).fit(fourth)
    assert merged.merge_shapes  # the method's default since 2026-12-24
    members = [m for m in merged.movements_ if m not in merged.keywords_]
    assert members, "some key motion is merged into another here"
    assert plain.movements_ == plain.merged_
    heads = {m: _key_motion(merged, m) for m in members}
    read = 0
    for X in fourth:
        shapes = merged.recognize(X)
        both = merged.recognize(X, members=True)
        assert recognize_reaction(merged, X) == tuple(both)
        assert recognize_reaction(plain, X) == tuple(plain.recognize(X))
        assert plain.recognize(X, members=True) == plain.recognize(X)
        # the shapes as before, and every member where the learner without the merge reads it
        assert [o for o in both if o.keyword in merged.keywords_] == shapes
        own = [o for o in plain.recognize(X) if o.keyword in members]
        assert [o for o in both if o.keyword in members] == own
        for o in own:  # inside an occurrence of the key motion it was merged into
            assert any(
                h.keyword == heads[o.keyword] and h.start <= o.start and o.stop <= h.stop
                for h in shapes
            )
        read += len(own)
    assert read, "the sessions hold some member's movements"
    for m, h in heads.items():
        assert m in merged.merged_[h] and h in merged.keywords_
    assert _key_motion(merged, merged.keywords_[0]) == merged.keywords_[0]
    with pytest.raises(InvalidTypeError, match="members must be True or False, got 'yes'"):
        merged.recognize(fourth[0], members="yes")


def _distance_to(learner, kw, frames):
    shape = np.asarray(learner.motions_[kw].trajectory, dtype=np.float64)
    frames = np.asarray(frames, dtype=np.float64)
    return dtw_distance(shape - shape.mean(axis=0), frames - frames.mean(axis=0))


def test_the_shape_merge_measures_the_spread_over_all_occurrences(monkeypatch):
    from keymotion import merging
    from keymotion.merging import same_shapes, shape_spread
    from keymotion.motion import KeyMotion
    from keymotion.occurrences import Occurrence

    # one line performed 10 % shorter, whose first eight occurrences happen to be its own
    # shape exactly (as sessions grouped by topic can make them): over those its spread is
    # 0 and it would stand apart; over all its occurrences it is the line it is
    line = np.c_[np.linspace(-50, 50, 40), np.zeros(40)]
    scales = {(1, 2): (0.7, 0.8, 1.2, 1.3) * 6, (3, 4): (0.9,) * 8 + (0.7, 0.8, 1.1, 1.2) * 4}
    pieces, spans, start = [], {}, 0
    for kw, kw_scales in scales.items():
        spans[kw] = []
        for scale in kw_scales:
            pieces.append(line * scale)
            spans[kw].append(Occurrence(0, start, start + 40, kw))
            start += 40
    X = np.concatenate(pieces)
    shapes = {(1, 2): line, (3, 4): line * 0.9}
    motions = {kw: KeyMotion(kw, np.array([20, 20]), shape[0], shape, 24)
               for kw, shape in shapes.items()}  # fmt: skip
    assert shape_spread(shapes[(3, 4)], spans[(3, 4)], [X], first=8) == 0.0
    assert shape_spread(shapes[(3, 4)], spans[(3, 4)], [X]) > 0.0
    assert same_shapes(list(shapes), spans, motions, [X]) == {(1, 2): ((1, 2), (3, 4))}
    # the method before measured the first eight (SPREAD_OVER_ALL=False, a row of the tables)
    monkeypatch.setattr(merging, "SPREAD_OVER_ALL", False)
    assert same_shapes(list(shapes), spans, motions, [X]) == {(1, 2): ((1, 2),), (3, 4): ((3, 4),)}


@pytest.fixture(scope="module")
def checked_and_read(fourth):
    """The method's learner on ``fourth`` and the same with occurrences read from the letters."""
    kwargs = dict(random_state=0, n_init=1)
    checked = _as_found(**kwargs).fit(fourth)
    read = _as_found(**kwargs, verify_shape=None)
    return checked, read.fit(fourth)


def test_shape_spread_is_the_median_distance_of_the_occurrences(fourth, checked_and_read):
    from keymotion.errors import InvalidInputError, InvalidTypeError
    from keymotion.merging import SPREAD_OCCURRENCES, shape_spread

    # recognition's spreads are measured on the first eight training occurrences before
    # they are checked; the merge's and the training check's on all of them
    learner, letters = checked_and_read
    assert SPREAD_OCCURRENCES == 8
    differ = 0
    for kw in learner.keywords_:
        occurrences = letters.occurrences_[kw]
        trajectory = learner.motions_[kw].trajectory
        distances = np.array([
            _distance_to(learner, kw, fourth[o.session][o.start : o.stop])
            if o.stop - o.start > 2 else np.nan  # too short to be measured
            for o in occurrences
        ])  # fmt: skip
        first, every = np.nanmedian(distances[:8]), np.nanmedian(distances)
        assert learner.shape_spreads_[kw] == pytest.approx(first, rel=1e-12)
        got = shape_spread(trajectory, occurrences, fourth, first=8)
        assert got == learner.shape_spreads_[kw]
        assert shape_spread(trajectory, occurrences, fourth, first=np.int64(8)) == got
        assert shape_spread(trajectory, occurrences, fourth) == pytest.approx(every, rel=1e-12)
        differ += len(occurrences) > 8 and not np.isclose(first, every)
    assert differ > 0, "some key motion here has more than eight occurrences"
    assert np.isnan(shape_spread(np.zeros((5, 3)), [], fourth))
    with pytest.raises(InvalidInputError, match="first must be 1 or more .* got 0; pass None"):
        shape_spread(trajectory, occurrences, fourth, first=0)
    for bad in (2.5, True, "8"):
        with pytest.raises(InvalidTypeError, match=f"first must be a whole number .* got {bad!r}"):
            shape_spread(trajectory, occurrences, fourth, first=bad)


def test_training_occurrences_are_those_that_look_like_their_key_motion(fourth, checked_and_read):
    from keymotion.merging import shape_spread

    learner, letters = checked_and_read
    assert learner.verify_shape == 2.0 and letters.verify_shape is None
    assert learner.keywords_ == letters.keywords_
    dropped = 0
    for kw in learner.keywords_:
        motion = learner.motions_[kw]
        np.testing.assert_array_equal(motion.trajectory, letters.motions_[kw].trajectory)
        spread = shape_spread(motion.trajectory, letters.occurrences_[kw], fourth)  # all of them
        limit = 2.0 * spread
        d, a, b = motion.exemplar
        want = [
            o
            for o in letters.occurrences_[kw]
            if o.stop - o.start <= 2  # nothing to compare
            or (o.session == d and o.start <= a and b <= o.stop)  # the frames it performs
            or np.isnan(spread)  # nothing to compare with
            or _distance_to(learner, kw, fourth[o.session][o.start : o.stop]) <= limit
        ]
        assert learner.occurrences_[kw] == want
        dropped += len(letters.occurrences_[kw]) - len(want)
    assert dropped > 0, "some training reading here does not look like its key motion"


def test_recognition_keeps_only_occurrences_that_look_like_their_key_motion(
    fourth, tmp_path, forge_model
):
    from keymotion.interaction import recognize_reaction
    from keymotion.io import ModelFileError, load_model, save_learner
    from keymotion.tutor import SimulatedTutor, fourth_vocabulary

    learner = _as_found(random_state=0, n_init=1)
    learner.fit(fourth)
    assert learner.verify_shape == 2.0  # the method's default since 2026-12-24
    tutor = SimulatedTutor(vocabulary=fourth_vocabulary())
    rng = np.random.default_rng(1)
    recordings = [*fourth, *(tutor.idle(rng) for _ in range(20))]
    head = {m: next(h for h in learner.keywords_ if groups[0] in learner.merged_[h])
            for m, groups in learner.movements_.items()}  # fmt: skip
    dropped = 0
    for X in recordings:
        for members in (False, True):
            verified = learner.recognize(X, members=members)
            learner.verify_shape = None  # the letters alone
            letters = learner.recognize(X, members=members)
            learner.verify_shape = 2.0
            want = [o for o in letters
                    if _distance_to(learner, head[o.keyword], X[o.start : o.stop])
                    <= 2.0 * learner.shape_spreads_[head[o.keyword]]]  # fmt: skip
            assert verified == want
            dropped += len(letters) - len(verified)
        assert recognize_reaction(learner, X) == tuple(learner.recognize(X, members=True))
    assert dropped > 0, "some reading here does not look like its key motion"
    # saved and loaded, it recognises the same
    folder = save_learner(learner, tmp_path / "m", data=fourth)
    back = load_model(folder).learner
    assert back.verify_shape == 2.0 and back.shape_spreads_ == learner.shape_spreads_
    for X in recordings[-5:]:
        assert back.recognize(X, members=True) == learner.recognize(X, members=True)
    n = len(learner.keywords_)
    forgeries = (
        (lambda a: a.pop("kw_shape_spread"), "spreads .* are missing"),
        (lambda a: a.update(kw_shape_spread=np.ones(n + 1)), "do not match"),
        (lambda a: a.update(kw_shape_spread=-2 * np.ones(n)), "do not match"),
    )
    for forged, why in forgeries:
        forge_model(folder, forged)
        with pytest.raises(ModelFileError, match=why):
            load_model(folder)


def test_verify_shape_is_checked_and_needs_the_exemplar(fourth):
    for bad in (0, -1.0, float("nan"), float("inf"), "2", True):
        learner = _as_found(verify_shape=bad)
        with pytest.raises(InvalidInputError, match="verify_shape must be None or a positive"):
            learner.fit(fourth[:2])
    rolled = _as_found(perform="rollout")
    assert rolled.verify_shape is None  # it compares with the exemplar
    forced = _as_found(perform="rollout", verify_shape=2)
    with pytest.raises(InvalidInputError, match="needs perform='exemplar'"):
        forced.fit(fourth[:2])
    plain = _as_found(verify_shape=None)
    plain.fit(fourth[:3])
    assert plain.shape_spreads_ == {}


def test_checked_occurrences_as_the_letters_give_them_are_saved_and_loaded(
    fourth, tmp_path, forge_model, assert_recognizes_training
):
    from keymotion.io import ModelFileError, load_model, save_learner

    # no alignment, no bouts: the occurrences are the letters' spans, cut and joined
    kwargs = dict(random_state=0, n_init=1, align=False, bouts=False, merge_shapes=False)
    learner = _as_found(**kwargs).fit(fourth)
    letters = _as_found(**kwargs, verify_shape=None)
    letters.fit(fourth)
    n, n_letters = (sum(map(len, m.occurrences_.values())) for m in (learner, letters))
    assert n < n_letters, "some readings here do not look like their key motion"
    assert_recognizes_training(learner, fourth)
    folder = save_learner(learner, tmp_path / "m", data=fourth)
    back = load_model(folder).learner
    assert back.occurrences_ == learner.occurrences_
    assert back.shape_spreads_ == learner.shape_spreads_

    def far_away(a):  # the first occurrence moved to where its keyword is not read
        a["occ_spans"][0] = (a["occ_spans"][0][0], 0, 1)

    forge_model(folder, far_away)
    with pytest.raises(ModelFileError, match="lies outside its session or away from"):
        load_model(folder)


def test_a_key_motion_of_two_motions_is_split_by_their_shapes(
    tmp_path, assert_recognizes_training, forge_model
):
    """The sixth vocabulary, seed 11: the rock (three strokes) is the ell's middle, and one key
    motion's bouts are ells and rocks alike (motif F1 0.33, docs/demo.md); split by shape,
    each side is one motion."""
    from keymotion.experiment import true_spans
    from keymotion.io import ModelFileError, keywords_record, load_model, save_learner
    from keymotion.tutor import SimulatedTutor, sixth_vocabulary

    tutor = SimulatedTutor(vocabulary=sixth_vocabulary())
    recordings = tutor.record_sessions(np.random.default_rng(11))
    sessions = [r.X for r in recordings]
    truth = true_spans(recordings, tutor)

    def motion_of(o):
        """The planted meaningful motion ``o`` overlaps most, or None."""
        best = max(
            ((min(b, o.stop) - max(a, o.start), name) for name, spans in truth.items()
             for s, a, b in spans if s == o.session),
            default=(0, None),
        )  # fmt: skip
        return best[1] if best[0] > 0 else None

    def shares(learner, kw):
        names = [motion_of(o) for o in learner.occurrences_[kw]]
        return {n: names.count(n) / len(names) for n in set(names)}

    kwargs = dict(random_state=11)
    plain = _as_found(split_shapes=None, **kwargs)
    plain.fit(sessions)
    split = _as_found(**kwargs)
    assert split.split_shapes == 0.5  # the method's default since 2026-12-25
    split.fit(sessions)
    assert plain.split_from_ == {}
    mixed = [kw for kw in plain.keywords_ if min(shares(plain, kw).get(m, 0) for m in truth) > 0.2]
    assert mixed, "without the split one key motion holds both motions"
    assert split.split_from_, "and with it some key motion is split"
    from keymotion.pipeline import _holds

    for child, parent in split.split_from_.items():
        assert split.keywords_.index(child) == split.keywords_.index(parent) + 1
        # its name reads as no other key motion (the contingency filter's inside count)
        assert not any(_holds(child, k) or _holds(k, child) for k in split.keywords_ if k != child)
        assert split.spellings(child) == split.spellings(parent)
        assert {o.keyword for o in split.occurrences_[child]} == {child}
        assert split.motions_[child].exemplar != split.motions_[parent].exemplar
    for parent in mixed:
        child = next(c for c, p in split.split_from_.items() if p == parent)
        a, b = shares(split, parent), shares(split, child)
        top_a, top_b = max(a, key=a.get), max(b, key=b.get)
        assert {top_a, top_b} == set(truth), (a, b)  # one motion each side
        assert a[top_a] >= 0.8 and b[top_b] >= 0.8, (a, b)
    # the key motions no split touched keep their occurrences (what one that misread
    # another's gives it: the next test)
    touched = {*split.split_from_, *split.split_from_.values(), *split.misread_}
    for kw in set(split.keywords_) - touched - set(split.misread_.values()):
        assert split.occurrences_[kw] == plain.occurrences_[kw]
    assert_recognizes_training(split, sessions)
    save_learner(split, tmp_path / "m", data=sessions)
    back = load_model(tmp_path / "m").learner
    assert back.split_shapes == 0.5 and back.split_from_ == split.split_from_
    assert back.keywords_ == split.keywords_ and back.occurrences_ == split.occurrences_
    assert back.misread_ == split.misread_
    assert_recognizes_training(back, sessions)
    record = keywords_record(split)
    by_letters = {tuple(r["letters"]): r for r in record["keywords"]}
    for child, parent in split.split_from_.items():
        assert by_letters[child]["split_from"] == list(parent)
        assert by_letters[child]["df2"] == by_letters[parent]["df2"]
        assert "split_from" not in by_letters[parent]
    index = {k: i for i, k in enumerate(split.keywords_)}
    saved = np.array([index[split.split_from_[k]] if k in split.split_from_ else -1 for k in index])
    child = next(iter(split.split_from_))
    for forged in (saved[:-1], np.where(saved >= 0, len(saved), saved), np.full_like(saved, -1)):
        forge_model(tmp_path / "m", lambda a, forged=forged: a.update(split_parent=forged))
        with pytest.raises(ModelFileError):
            load_model(tmp_path / "m")
    cycle = saved.copy()
    cycle[split.keywords_.index(split.split_from_[child])] = split.keywords_.index(child)
    forge_model(tmp_path / "m", lambda a: a.update(split_parent=cycle))
    with pytest.raises(ModelFileError, match="split_parent does not name a key motion"):
        load_model(tmp_path / "m")
    for bad in (0.0, 1.0, "0.5", True):
        with pytest.raises(InvalidInputError, match="split_shapes must be None or the silhouette"):
            _as_found(split_shapes=bad).fit(sessions[:2])
    with pytest.raises(InvalidInputError, match="needs perform='exemplar'"):
        KeyMotionLearner.from_method(
            "keymotion-positions", split_shapes=0.5, perform="rollout", verify_shape=None
        ).fit(sessions[:2])


def test_a_split_side_of_another_key_motions_movements_is_given_to_it(
    tmp_path, assert_recognizes_training, forge_model
):
    """The alternative vocabulary, seed 5: the bouts of two keywords of a rest and a stroke
    hold some triangles, most of which the triangle's own key motion holds too; split off by
    their shape, they are the triangle's and no key motion of their own."""
    from keymotion.io import ModelFileError, load_model, save_learner
    from keymotion.merging import bouts_held
    from keymotion.tutor import SimulatedTutor, alternative_vocabulary

    tutor = SimulatedTutor(vocabulary=alternative_vocabulary())
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(5))]
    kwargs = dict(random_state=5, verify_shape=None)  # the occurrences before the check
    plain = _as_found(split_shapes=None, **kwargs)
    plain.fit(sessions)
    split = _as_found(**kwargs)
    assert split.split_shapes == 0.5  # the method's default since 2026-12-25
    split.fit(sessions)
    assert split.misread_ and not split.split_from_
    assert split.keywords_ == plain.keywords_
    for kw, target in split.misread_.items():
        assert target in split.keywords_ and target not in split.misread_
        kept = set(split.occurrences_[kw])
        left = [o for o in plain.occurrences_[kw] if o not in kept]
        assert left and kept < set(plain.occurrences_[kw])
        # at least half of them were the target's own movements; now all of them are
        assert 2 * bouts_held(left, plain.occurrences_[target]) >= len(left)
        assert bouts_held(left, split.occurrences_[target]) == len(left)
        assert split.motions_[target].exemplar == plain.motions_[target].exemplar
    assert_recognizes_training(split, sessions)
    save_learner(split, tmp_path / "m", data=sessions)
    back = load_model(tmp_path / "m").learner
    assert back.misread_ == split.misread_ and back.occurrences_ == split.occurrences_
    assert_recognizes_training(back, sessions)
    index = {k: i for i, k in enumerate(split.keywords_)}
    of = np.array([index[k] for k in split.misread_])
    for forged in (dict(misread_by=of), dict(misread_of=of + len(index)), dict(misread_by=of[:0])):
        forge_model(tmp_path / "m", lambda a, forged=forged: a.update(forged))
        with pytest.raises(ModelFileError, match="misread_of and misread_by do not pair"):
            load_model(tmp_path / "m")
    forge_model(tmp_path / "m", lambda a: a.pop("misread_by"))
    with pytest.raises(ModelFileError, match="misread_of and misread_by do not pair"):
        load_model(tmp_path / "m")


def test_a_movement_given_by_another_key_motion_is_kept_once_by_shape():
    from keymotion.occurrences import Occurrence
    from keymotion.pipeline import _given_to

    t = np.linspace(0, 1, 30)[:, None]
    shape = np.hstack([np.sin(2 * np.pi * t), t])  # the key motion's own shape
    session = np.zeros((200, 2))
    session[0:30] = shape + 5  # its shape, wherever performed
    session[40:70] = shape
    session[45:70, 0] = 0  # ... with its second half flat
    session[100:130] = shape
    kw, other = (1, 2), (3, 4)
    own = [Occurrence(0, 45, 70, kw), Occurrence(0, 100, 130, kw)]
    given = [
        Occurrence(0, 0, 30, other),  # a movement of its own: added
        Occurrence(0, 40, 70, other),  # nearer the shape than the own one there: replaces it
        Occurrence(0, 90, 130, other),  # ten still frames more: farther, left out
    ]
    out = _given_to(own, given, [session], shape - shape.mean(axis=0))
    assert [(o.start, o.stop, o.keyword) for o in out] == [
        (0, 30, other), (40, 70, other), (100, 130, kw)
    ]  # fmt: skip
    assert _given_to(own, [], [session], shape) == own


def test_a_name_holds_another_where_its_letters_stand_in_a_row_inside_it():
    from keymotion.pipeline import _holds

    assert _holds((0, 4, 3, 6, 5, 2, 7, 2), (0, 4, 3, 6, 5, 2))
    assert _holds((7, 2), (7, 2)) and _holds((1, 7, 2), (7, 2))
    assert not _holds((7, 3, 2), (7, 2)) and not _holds((7, 2), (1, 7, 2))
