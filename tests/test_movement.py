"""Movement onset/offset trimming of key-motion occurrences (keymotion.movement)."""

from __future__ import annotations

import json
from unittest import mock

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from keymotion import KeyMotionLearner
from keymotion.datasets import make_motif_sessions
from keymotion.errors import InvalidInputError, InvalidTypeError
from keymotion.io import ModelFileError, load_model, save_learner
from keymotion.movement import (
    STILL_HYSTERESIS,
    movement_speed,
    split_span,
    still_frames,
    trim_span,
)
from keymotion.tutor import minimum_jerk


def test_speed_is_the_norm_of_the_smoothed_frame_difference():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(40, 3))
    # window 1: the plain frame difference.
    v = movement_speed(X, window=1)
    np.testing.assert_allclose(v[1:], np.linalg.norm(np.diff(X, axis=0), axis=1))
    assert v[0] == v[1]
    # window 3: a centred moving average with the edge frames repeated, by hand.
    P = np.vstack([X[:1], X, X[-1:]])
    S = (P[:-2] + P[1:-1] + P[2:]) / 3
    np.testing.assert_allclose(
        movement_speed(X, window=3)[1:], np.linalg.norm(np.diff(S, axis=0), axis=1)
    )
    # even windows lean one frame late, like the padding says.
    P = np.vstack([X[:1], X, X[-1:], X[-1:]])
    S = (P[:-3] + P[1:-2] + P[2:-1] + P[3:]) / 4
    np.testing.assert_allclose(
        movement_speed(X, window=4)[1:], np.linalg.norm(np.diff(S, axis=0), axis=1)
    )
    assert movement_speed(X[:1]).tolist() == [0.0]


def test_rest_letters_at_both_ends_are_cut_where_the_hand_rests():
    rest = np.zeros((30, 3))
    stroke = minimum_jerk([0, 0, 0], [0, 0, 250], 25)
    back = minimum_jerk([0, 0, 250], [0, 0, 0], 25)
    X = np.vstack([rest, stroke, np.repeat(stroke[-1:], 6, 0), back, rest])
    v = movement_speed(X, window=1)
    thr = 0.05 * v.max()
    # The rest letters overrun the movement: rest [0, 36), up-pause-down [36, 80), rest [80, 116).
    a, b = trim_span(v, 0, 116, 0.05, head=36, tail=80)
    assert 30 < a < 36 and v[a - 1] < thr and np.all(v[a:36] >= thr)
    assert 80 < b < 86 and v[b] < thr and np.all(v[80:b] >= thr)
    # the pause at the top (an inner letter) stays, although the hand stops there.
    assert v[56:60].max() < thr and a < 56 < 60 < b


def test_the_next_movement_in_the_tail_run_does_not_stretch_the_span():
    v = np.array([0.0, 0.0, 5.0, 9.0, 5.0, 0.0, 0.0, 0.0, 4.0, 8.0])
    # tail run [5, 10) is a rest that ends where the next movement starts
    assert trim_span(v, 0, 10, 0.1, head=2, tail=5) == (2, 5)
    # without the run bounds the middle splits head and tail
    assert trim_span(v, 0, 10, 0.1) == (2, 5)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.floats(0, 100, allow_nan=False), min_size=1, max_size=30),
    st.data(),
    st.floats(0.01, 0.99),
)
def test_trimmed_span_is_inside_and_never_empty(values, data, fraction):
    v = np.array(values)
    n = len(v)
    start = data.draw(st.integers(0, n - 1))
    stop = data.draw(st.integers(start + 1, n))
    head = data.draw(st.integers(start, stop))
    tail = data.draw(st.integers(start, stop))
    floors = data.draw(st.sampled_from([(0.0, 0.0), (0.0, 30.0), (30.0, 0.0), (20.0, 50.0)]))
    a, b = trim_span(v, start, stop, fraction, head=head, tail=tail, head_floor=floors[0],
                     tail_floor=floors[1])  # fmt: skip
    assert start <= a < b <= stop
    threshold = fraction * v[start:stop].max()
    # still: below the fraction of the peak, or below the run's own floor
    still_head, still_tail = (v < max(threshold, floor) for floor in floors)
    if (a, b) != (start, stop):
        # onset: one past the head run's last still frame; nothing still from there on
        assert a == start or (start < a <= head and still_head[a - 1])
        assert not still_head[a:head].any()
        # offset: the tail run's first still frame; nothing still before it
        assert b == stop or (tail <= b < stop and still_tail[b])
        assert not still_tail[tail:b].any()
    if floors == (0.0, 0.0):
        assert (a, b) == trim_span(v, start, stop, fraction, head=head, tail=tail)


def test_a_rest_in_the_noise_is_trimmed_at_the_floor_only_where_asked():
    rng = np.random.default_rng(0)
    rest = rng.normal(0.0, 4.0, (30, 3))  # 4 mm of sensor noise at rest
    stroke = minimum_jerk([0, 0, 0], [0, 0, 150], 25)
    X = np.vstack([rest, stroke + rng.normal(0.0, 4.0, stroke.shape), stroke[-1] + rest])
    v = movement_speed(X)
    noise = np.percentile(v, 10)
    assert noise > 0.05 * v.max()  # the resting hand is faster than 5 % of the peak
    # without a floor a rest is still only where the noise dips under 5 % of the peak
    a0, b0 = trim_span(v, 0, 85, 0.05, head=30, tail=55)
    dips = np.flatnonzero(v < 0.05 * v.max())
    assert a0 == dips[dips < 30][-1] + 1 and b0 == dips[dips >= 55][0]
    a, b = trim_span(v, 0, 85, 0.05, head=30, tail=55, head_floor=3 * noise, tail_floor=3 * noise)
    assert 26 <= a <= 32 and 53 <= b <= 59  # cut about where the stroke starts and stops
    assert trim_span(v, 0, 85, 0.05, head=30, tail=55, head_floor=3 * noise) == (a, b0)


def test_bad_arguments():
    with pytest.raises(InvalidInputError, match=r"\(T, D\) array"):
        movement_speed(np.zeros(5))
    with pytest.raises(InvalidInputError, match="at least 1 frame"):
        movement_speed(np.zeros((5, 2)), window=0)
    with pytest.raises(InvalidTypeError, match="integer number of frames"):
        movement_speed(np.zeros((5, 2)), window=2.5)
    data = make_motif_sessions(n_per_topic=1, n_frames=200, random_state=0)
    for trim, error in (
        (0.0, InvalidInputError),
        (1.5, InvalidInputError),
        ("x", InvalidTypeError),
    ):
        with pytest.raises(error, match="trim"):
            KeyMotionLearner(n_states=4, n_iter=2, trim=trim).fit(data.sessions)


@pytest.fixture(scope="module")
def trimmed():
    data = make_motif_sessions(random_state=0)
    kwargs = dict(n_states=10, n_iter=5, random_state=0)
    whole = KeyMotionLearner(**kwargs).fit(data.sessions)
    cut = KeyMotionLearner(**kwargs, trim=0.05).fit(data.sessions)
    return data, whole, cut


def test_learner_trims_occurrences_and_nothing_else(trimmed, assert_recognizes_training):
    data, whole, cut = trimmed
    assert cut.keywords_ == whole.keywords_ and cut.keywords_
    n_shorter = 0
    for kw in whole.keywords_:
        np.testing.assert_array_equal(cut.motion(kw).trajectory, whole.motion(kw).trajectory)
        assert len(cut.occurrences_[kw]) == len(whole.occurrences_[kw])
        for o, w in zip(cut.occurrences_[kw], whole.occurrences_[kw], strict=True):
            assert o.session == w.session and w.start <= o.start < o.stop <= w.stop
            speed = movement_speed(data.sessions[o.session])
            assert (o.start, o.stop) == trim_span(
                speed, w.start, w.stop, 0.05,
                head=int(_run_end(whole, o.session, w.start)),
                tail=int(_run_start(whole, o.session, w.stop)),
            )  # fmt: skip
            n_shorter += o.n_frames < w.n_frames
    assert n_shorter > 0, "some occurrence here begins or ends with a rest letter"
    # recognition trims the same way: a training session gives its training occurrences.
    assert_recognizes_training(cut, data.sessions)


def test_a_noisy_sensor_trims_rest_letters_at_the_floor_and_recognition_does_too(
    tmp_path, assert_recognizes_training
):
    import json

    from keymotion import occurrences, pipeline
    from keymotion.io import ModelFileError
    from keymotion.tutor import SimulatedTutor, held_out_vocabulary

    # 5 mm of sensor noise: a resting hand is faster than 5 % of the beckon's peak
    tutor = SimulatedTutor(vocabulary=held_out_vocabulary(), noise_mm=5.0)
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(9))]
    speeds = [movement_speed(X) for X in sessions]
    floor = occurrences.trim_floor(speeds, 0.05)
    assert floor > 0
    kwargs = dict(n_states=10, n_iter=5, random_state=0)
    whole = KeyMotionLearner(**kwargs).fit(sessions)
    cut = KeyMotionLearner(**kwargs, trim=0.05).fit(sessions)
    assert cut.trim_floor_ == floor and whole.trim_floor_ == 0.0
    rest = set(cut.rest_letters_)
    assert rest and cut.rest_letters_ == occurrences.rest_letters(cut.documents_, speeds)
    n_floored = 0
    for kw in whole.keywords_:
        for o, w in zip(cut.occurrences_[kw], whole.occurrences_[kw], strict=True):
            doc = cut.documents_[o.session]
            i = int(np.searchsorted(doc.starts, w.start, side="right")) - 1
            j = int(np.searchsorted(doc.starts, w.stop - 1, side="right")) - 1
            head_floor, tail_floor = (floor * (doc.letters[k] in rest) for k in (i, j))
            assert (o.start, o.stop) == trim_span(
                speeds[o.session], w.start, w.stop, 0.05,
                head=int(_run_end(whole, o.session, w.start)),
                tail=int(_run_start(whole, o.session, w.stop)),
                head_floor=head_floor, tail_floor=tail_floor,
            )  # fmt: skip
            n_floored += head_floor > 0 or tail_floor > 0
    assert n_floored > 0
    assert_recognizes_training(cut, sessions)
    # the floor comes back with the model, so recognition trims as in training
    save_learner(cut, tmp_path / "m")
    back = load_model(tmp_path / "m").learner
    assert back.trim_floor_ == cut.trim_floor_ and back.rest_letters_ == cut.rest_letters_
    assert [o.stop - o.start for o in back.recognize(sessions[3])] == [
        o.stop - o.start for o in cut.recognize(sessions[3])
    ]
    # TRIM_REST_AT_FLOOR=False, the method before: the 5 % rule alone (and without
    # MOVING_KEYWORDS nothing else reads the rest letters)
    with mock.patch.object(occurrences, "TRIM_REST_AT_FLOOR", False):
        before = KeyMotionLearner(**kwargs, trim=0.05).fit(sessions)
        assert before.trim_floor_ == 0.0 and before.rest_letters_ == cut.rest_letters_
        with mock.patch.object(pipeline, "MOVING_KEYWORDS", False):
            assert KeyMotionLearner(**kwargs, trim=0.05).fit(sessions).rest_letters_ == ()
    assert before.occurrences_ != cut.occurrences_
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    for bad in (-1.0, "4", True):
        meta["fit"]["trim_floor"] = bad
        (tmp_path / "m" / "model.json").write_text(json.dumps(meta))
        with pytest.raises(ModelFileError, match="fit.trim_floor"):
            load_model(tmp_path / "m")


def _run_end(learner, session, frame):
    doc = learner.documents_[session]
    i = int(np.searchsorted(doc.starts, frame, side="right")) - 1
    return doc.starts[i] + doc.durations[i]


def _run_start(learner, session, frame):
    doc = learner.documents_[session]
    i = int(np.searchsorted(doc.starts, frame - 1, side="right")) - 1
    return doc.starts[i]


def test_trimmed_model_round_trips_and_forged_spans_are_refused(tmp_path, trimmed, forge_model):
    from keymotion.io import ModelFileError

    _, _, cut = trimmed
    save_learner(cut, tmp_path / "m")
    back = load_model(tmp_path / "m").learner
    assert (back.trim, back.trim_window) == (0.05, 5)
    assert back.occurrences_ == cut.occurrences_

    def outside(arrays):  # an occurrence outside its letters
        arrays["occ_spans"][0, 2] += 10_000

    forge_model(tmp_path / "m", outside)
    with pytest.raises(ModelFileError, match="does not match its letters"):
        load_model(tmp_path / "m")


def test_learner_with_a_join_gap_recognizes_its_training_and_round_trips(
    tmp_path, assert_recognizes_training
):
    from keymotion.tutor import SimulatedTutor, alternative_vocabulary

    tutor = SimulatedTutor(vocabulary=alternative_vocabulary())
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(1), n_per_topic=3)]
    # joining alone: no rest chosen, occurrences as the letters give them (no alignment)
    kwargs = dict(random_state=1, n_init=1, split_rest=0, align=False, bouts=False)
    kwargs["verify_shape"] = None  # every reading of the letters (tests/test_bouts.py)
    kwargs["noise_floor"] = None  # as found, before the noise floor
    touching = KeyMotionLearner.from_method("keymotion-positions", **kwargs).fit(sessions)
    paused = KeyMotionLearner.from_method("keymotion-positions", **kwargs, join_gap=10)
    paused.fit(sessions)
    assert paused.keywords_ == touching.keywords_
    n_touch = sum(map(len, touching.occurrences_.values()))
    n_paused = sum(map(len, paused.occurrences_.values()))
    assert n_paused < n_touch, "some repetitions here are a brief pause apart"
    for kw in paused.keywords_:  # every joined occurrence is a run of the touching ones
        inner = iter(touching.occurrences_[kw])
        for o in paused.occurrences_[kw]:
            first = last = next(inner)
            while last.stop < o.stop:
                nxt = next(inner)
                assert nxt.start - last.stop <= 10, "joined across at most 10 frames"
                last = nxt
            assert (o.session, o.start, o.stop) == (first.session, first.start, last.stop)
        assert next(inner, None) is None
    assert_recognizes_training(paused, sessions)
    save_learner(paused, tmp_path / "g")
    back = load_model(tmp_path / "g").learner
    assert back.join_gap == 10 and back.occurrences_ == paused.occurrences_
    for bad in (-1, 2.5, True):
        with pytest.raises(InvalidInputError, match="join_gap must be an integer"):
            KeyMotionLearner(join_gap=bad).fit(sessions[:2])
    with pytest.raises(InvalidInputError, match="join_gap=5 needs join_repeats=True"):
        KeyMotionLearner(join_gap=5, trim=0.05).fit(sessions[:2])


def _rests_by_hand(speed, start, stop, fraction, rest):
    """The still runs of at least ``rest`` frames strictly inside [start, stop), by a loop.

    A run starts below the threshold and lasts until the speed reaches
    STILL_HYSTERESIS times it (a Schmitt trigger).
    """
    low = fraction * max(speed[start:stop])
    high = STILL_HYSTERESIS * low
    runs, t = [], start
    while t < stop:
        if speed[t] < low:
            u = t
            while u < stop and speed[u] < high:
                u += 1
            if t > start and u < stop and u - t >= rest:
                runs.append((t, u))
            t = u
        else:
            t += 1
    return runs


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.sampled_from([0.0, 0.01, 0.5, 1.0, 3.0]), min_size=1, max_size=40),
    st.integers(1, 6),
    st.data(),
)
def test_split_span_drops_exactly_the_inner_rests(values, rest, data):
    speed = np.array(values)
    start = data.draw(st.integers(0, len(speed) - 1))
    stop = data.draw(st.integers(start + 1, len(speed)))
    pieces = split_span(speed, start, stop, 0.1, rest)
    if not speed[start:stop].max() > 0:
        assert pieces == [(start, stop)]
        return
    rests = _rests_by_hand(speed, start, stop, 0.1, rest)
    # the pieces are what lies between the rests, in time order, none empty
    bounds = [start, *[x for r in rests for x in r], stop]
    assert pieces == list(zip(bounds[::2], bounds[1::2], strict=True))
    assert all(a < b for a, b in pieces)
    # a rest starts still and ends moving; nothing in it reaches twice the threshold
    peak = speed[start:stop].max()
    kept = np.zeros(len(speed), dtype=bool)
    for a, b in pieces:
        kept[a:b] = True
        assert a == start or speed[a] >= STILL_HYSTERESIS * 0.1 * peak
        assert b == stop or speed[b - 1] >= 0.1 * peak
        assert b == stop or speed[b] < 0.1 * peak
    assert np.all(speed[start:stop][~kept[start:stop]] < STILL_HYSTERESIS * 0.1 * peak)


def test_a_rest_is_not_broken_by_noise_below_twice_the_threshold():
    # a 20-frame rest whose noise crosses the 5 % threshold (0.5) but never reaches 10 %
    rest = np.where(np.arange(20) % 3 == 1, 0.8, 0.2)
    speed = np.r_[np.full(5, 10.0), rest, np.full(5, 10.0)]
    assert split_span(speed, 0, 30, 0.05, rest=12) == [(0, 5), (25, 30)]
    assert still_frames(speed, 0.5)[5:25].all() and not still_frames(speed, 0.5)[:5].any()
    # one frame at twice the threshold ends the rest: two pauses of 12 frames or less
    speed[15] = 1.0
    assert split_span(speed, 0, 30, 0.05, rest=12) == [(0, 30)]
    # still frames with hysteresis are a superset of those below the threshold
    rng = np.random.default_rng(0)
    v = rng.exponential(1.0, 500)
    assert np.all(still_frames(v, 0.7)[v < 0.7])


def test_learner_cut_at_rests_finds_each_repetition_recognizes_and_round_trips(
    tmp_path, assert_recognizes_training
):
    from keymotion.occurrences import training_tokens
    from keymotion.tutor import SimulatedTutor, held_out_vocabulary

    # beckons: strokes through the rest posture, so a word can run over a rest
    tutor = SimulatedTutor(vocabulary=held_out_vocabulary())
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(0), n_per_topic=3)]
    kwargs = dict(random_state=0, n_init=1, join_gap=11, align=False, bouts=False)
    kwargs["verify_shape"] = None  # every reading of the letters (tests/test_bouts.py)
    kwargs["noise_floor"] = None  # as found, before the noise floor
    whole = KeyMotionLearner.from_method("keymotion-positions", **kwargs, split_rest=0)
    whole.fit(sessions)
    cut = KeyMotionLearner.from_method("keymotion-positions", **kwargs, split_rest=12)
    cut.fit(sessions)
    assert cut.keywords_ == whole.keywords_
    speeds = [movement_speed(X, cut.trim_window) for X in sessions]

    def pieces(rest):  # the trimmed occurrences before any joining
        args = (cut.extraction_, cut.documents_, sessions, cut.trim, cut.trim_window)
        toks = training_tokens(*args, False, cut.variants_, 0, rest)
        return {kw: [t.occurrence for t in ts] for kw, ts in toks.items()}

    uncut, split = pieces(0), pieces(12)
    n_rests = 0
    for kw in cut.keywords_:
        for o in uncut[kw]:
            n_rests += len(split_span(speeds[o.session], o.start, o.stop, cut.trim, 12)) - 1
        for o in split[kw]:  # no piece holds a rest, and each lies in an uncut occurrence
            assert split_span(speeds[o.session], o.start, o.stop, cut.trim, 12) == [
                (o.start, o.stop)
            ]
            assert any(
                p.session == o.session and p.start <= o.start < o.stop <= p.stop for p in uncut[kw]
            )
    assert n_rests > 0, "some occurrences here run over a rest"
    assert sum(map(len, split.values())) == sum(map(len, uncut.values())) + n_rests
    assert sum(map(len, cut.occurrences_.values())) > sum(map(len, whole.occurrences_.values()))
    assert_recognizes_training(cut, sessions)
    save_learner(cut, tmp_path / "s")
    back = load_model(tmp_path / "s").learner
    assert back.split_rest == 12 and back.occurrences_ == cut.occurrences_
    for bad in (-1, 2.5, True, "12"):
        with pytest.raises(InvalidInputError, match="split_rest must be an integer"):
            KeyMotionLearner(split_rest=bad, trim=0.05).fit(sessions[:2])
    with pytest.raises(InvalidInputError, match="split_rest=12 needs trim"):
        KeyMotionLearner(split_rest=12).fit(sessions[:2])


def test_joined_occurrences_are_runs_of_trimmed_ones_and_round_trip(
    tmp_path, forge_model, assert_recognizes_training
):
    from keymotion.io import ModelFileError
    from keymotion.tutor import SimulatedTutor, alternative_vocabulary

    # waves: the person's side-to-side cycles follow each other without a rest
    tutor = SimulatedTutor(vocabulary=alternative_vocabulary())
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(1), n_per_topic=3)]
    # for positions, never cut at rests; occurrences as the letters give them
    kwargs = dict(random_state=1, n_init=1, split_rest=0, align=False, bouts=False)
    kwargs["verify_shape"] = None  # every reading of the letters (tests/test_bouts.py)
    kwargs["noise_floor"] = None  # as found, before the noise floor
    cut = KeyMotionLearner.from_method("keymotion-positions", **kwargs, join_repeats=False)
    cut.fit(sessions)
    joined = KeyMotionLearner.from_method("keymotion-positions", **kwargs).fit(sessions)
    assert joined.keywords_ == cut.keywords_
    n_joined = 0
    for kw in cut.keywords_:
        parts = iter(cut.occurrences_[kw])
        for o in joined.occurrences_[kw]:
            first = next(parts)
            last = first
            while last.stop < o.stop:
                nxt = next(parts)
                assert nxt.start <= last.stop, "only touching occurrences are joined"
                last = nxt
            assert (o.session, o.start, o.stop) == (first.session, first.start, last.stop)
            n_joined += last is not first
        assert next(parts, None) is None
    assert n_joined > 0, "some repetitions here follow each other without a rest"
    assert_recognizes_training(joined, sessions)
    save_learner(joined, tmp_path / "j")
    assert load_model(tmp_path / "j").learner.occurrences_ == joined.occurrences_

    def empty(arrays):  # an empty occurrence
        arrays["occ_spans"][0, 1] = arrays["occ_spans"][0, 2]

    forge_model(tmp_path / "j", empty)
    with pytest.raises(ModelFileError, match="does not match its letters"):
        load_model(tmp_path / "j")
    with pytest.raises(InvalidInputError, match="join_repeats=True needs trim"):
        KeyMotionLearner(n_states=4, n_iter=2, join_repeats=True).fit(sessions)


def test_auto_rest_picks_the_candidate_with_the_most_alike_occurrences(
    tmp_path, assert_recognizes_training
):
    import json

    from keymotion.io import ModelFileError
    from keymotion.occurrences import training_occurrences
    from keymotion.rests import duration_spread
    from keymotion.tutor import SimulatedTutor, held_out_vocabulary

    tutor = SimulatedTutor(vocabulary=held_out_vocabulary())
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(2), n_per_topic=3)]
    settings = dict(
        random_state=0,
        n_init=1,
        split_rest="auto",
        align=False,
        bouts=False,  # the occurrences the rest gives, not extended (tests/test_bouts.py)
        verify_shape=None,  # nor checked against the key motion's shape
    )
    auto = KeyMotionLearner.from_method("keymotion-positions", **settings).fit(sessions)
    curve = auto.rest_curve_
    # no rest shorter than the speed's window (REST_FLOOR_AT_WINDOW)
    assert curve.shape[1] == 2 and np.all(np.diff(curve[:, 0]) > 0)
    assert curve[0, 0] == auto.trim_window == 5
    # nor longer than the gap between pauses and rests (CUT_WITHIN_GAP): the same curve
    from keymotion import pipeline, rests

    speeds = [movement_speed(X, auto.trim_window) for X in sessions]
    gap = rests.still_gap(speeds, auto.trim, auto.trim_floor_, shortest=auto.trim_window)
    args = (auto.extraction_, auto.documents_, sessions, auto.trim, auto.trim_window)
    _, uncapped = rests.choose_rest(*args, auto.variants_, shortest=5)
    assert curve[-1, 0] <= gap < uncapped[-1, 0]
    np.testing.assert_array_equal(curve, uncapped[uncapped[:, 0] <= gap])
    for bad in (4, 2.5, True):  # below shortest, not a whole number of frames
        with pytest.raises(InvalidInputError, match="longest must be None or an integer"):
            rests.choose_rest(*args, auto.variants_, shortest=5, longest=bad)
    with mock.patch.object(pipeline, "CUT_WITHIN_GAP", False):  # the method before
        assert pipeline.method_constants()["cut_within_gap"] is False
        anyrest = KeyMotionLearner.from_method("keymotion-positions", **settings).fit(sessions)
    np.testing.assert_array_equal(anyrest.rest_curve_, uncapped)
    best = int(np.nanargmin(curve[:, 1]))
    assert (auto.split_rest_, auto.join_gap_) == (int(curve[best, 0]), int(curve[best, 0]) - 1)
    assert np.all(curve[:best, 1] > curve[best, 1])  # ties go to the shortest rest

    def occurrences(n):  # the public path, computed afresh for one candidate
        args = (auto.extraction_, auto.documents_, sessions, auto.trim, auto.trim_window, True)
        return training_occurrences(*args, auto.variants_, n - 1, n)

    assert auto.occurrences_ == occurrences(auto.split_rest_)
    for i in np.linspace(0, len(curve) - 1, 8).astype(int):  # the fast search agrees with it
        n = int(curve[i, 0])
        assert curve[i, 1] == pytest.approx(duration_spread(occurrences(n)))
    # within one standard error of the best (REST_WITHIN_SE): the SE from the public path
    repeated = [o for o in occurrences(auto.split_rest_).values() if len(o) >= 2]
    logs = [np.log([x.n_frames for x in o]) for o in repeated]
    se = np.sqrt(sum(x.std() ** 2 / (2 * (x.size - 1)) for x in logs)) / len(logs)
    expected = int(curve[np.flatnonzero(curve[:, 1] <= curve[best, 1] + se)[0], 0])
    rest_se, curve_se = rests.choose_rest(
        *args, auto.variants_, shortest=auto.trim_window, within_se=True, longest=gap
    )
    np.testing.assert_array_equal(curve_se, curve)
    assert rest_se == expected < auto.split_rest_  # seed 2: 5 frames within the SE of 9
    with mock.patch.object(pipeline, "REST_WITHIN_SE", True):
        assert pipeline.method_constants()["rest_within_se"] is True
        within = KeyMotionLearner.from_method("keymotion-positions", **settings).fit(sessions)
    assert within.split_rest_ == rest_se and within.join_gap_ == rest_se - 1
    assert_recognizes_training(auto, sessions)
    save_learner(auto, tmp_path / "a")
    back = load_model(tmp_path / "a").learner
    assert back.split_rest == "auto" and back.occurrences_ == auto.occurrences_
    assert (back.split_rest_, back.join_gap_) == (auto.split_rest_, auto.join_gap_)
    np.testing.assert_array_equal(back.rest_curve_, curve)
    meta = json.loads((tmp_path / "a" / "model.json").read_text())
    assert meta["learner"]["split_rest"] == "auto"
    meta["fit"]["join_gap"] = auto.join_gap_ + 3  # an edited file
    (tmp_path / "a" / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ModelFileError, match="fit.split_rest and fit.join_gap"):
        load_model(tmp_path / "a")
    meta["fit"]["join_gap"] = auto.join_gap_
    for curve in ([[2, 0.5, 1.0], [3, 0.4, 1.0]], None, "flat"):  # not (n, 2); missing; text
        meta["fit"]["rest_curve"] = curve
        (tmp_path / "a" / "model.json").write_text(json.dumps(meta))
        with pytest.raises(ModelFileError, match="fit.rest_curve"):
            load_model(tmp_path / "a")
    # a floor under the candidates: the same curve from the floor on, its best there
    from keymotion.rests import choose_rest

    rest, floored = choose_rest(*args, auto.variants_, shortest=9, longest=gap)
    above = auto.rest_curve_[auto.rest_curve_[:, 0] >= 9]
    assert floored[0, 0] == 9 and np.all(floored[:, 0] >= 9)
    np.testing.assert_allclose(floored[1:], above[above[:, 0] > 9])
    assert rest == int(floored[int(np.nanargmin(floored[:, 1])), 0]) >= 9
    for bad in (1, 2.5, True):
        with pytest.raises(InvalidInputError, match="shortest must be an integer"):
            choose_rest(*args, auto.variants_, shortest=bad)
    # the method before (candidates from 2 frames): the same curve from the window on
    rest, from_two = choose_rest(*args, auto.variants_, longest=gap)
    assert from_two[0, 0] == 2
    np.testing.assert_allclose(from_two[from_two[:, 0] > 5], auto.rest_curve_[1:])
    unjoined = KeyMotionLearner(split_rest="auto", trim=0.05).fit(sessions[:2])
    assert (unjoined.split_rest_, unjoined.rest_curve_) == (0, None)  # nothing to choose
    with pytest.raises(InvalidInputError, match="Pass split_rest=0 to join across"):
        KeyMotionLearner(split_rest="auto", trim=0.05, join_repeats=True, join_gap=4).fit(
            sessions[:2]
        )


def test_learner_groups_spellings_alike_at_rest(tmp_path):
    import json

    from keymotion import occurrences, pipeline
    from keymotion.io import ModelFileError
    from keymotion.tutor import SimulatedTutor, held_out_vocabulary

    # 5 mm of sensor noise: the beckon passes through rest states that change by session
    tutor = SimulatedTutor(vocabulary=held_out_vocabulary(), noise_mm=5.0)
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(9))]
    plain = KeyMotionLearner.from_method("keymotion-positions", random_state=9).fit(sessions)
    # the trim reads the rest letters too (TRIM_REST_AT_FLOOR), the variants do not
    assert plain.rest_letters_ != () and plain.trim_floor_ > 0
    with mock.patch.object(pipeline, "REST_LETTERS_ALIKE", True):
        assert pipeline.method_constants()["rest_letters_alike"] is True
        alike = KeyMotionLearner.from_method("keymotion-positions", random_state=9).fit(sessions)
        speeds = [movement_speed(X, alike.trim_window) for X in sessions]
        assert alike.rest_letters_ == occurrences.rest_letters(alike.documents_, speeds) != ()
        rest = set(alike.rest_letters_)

        def skeleton(kw):
            return tuple(-1 if x in rest else x for x in kw)

        # every group is a union of the plain groups whose heads read alike at rest
        assert plain.documents_ == alike.documents_
        joined = 0
        for head, spellings in alike.variants_.items():
            members = [r for r in plain.variants_ if plain.variants_[r][0] in spellings]
            assert sorted(k for r in members for k in plain.variants_[r]) == sorted(spellings)
            assert len({skeleton(r) for r in members}) == 1 and head in members
            joined += len(members) > 1
        assert joined >= 1 and len(alike.variants_) < len(plain.variants_)
        save_learner(alike, tmp_path / "a")
        back = load_model(tmp_path / "a").learner
    assert back.rest_letters_ == alike.rest_letters_ and back.variants_ == alike.variants_
    assert back.occurrences_ == alike.occurrences_
    # a keymotion without the option loads it as it was learned (and says so)
    from keymotion.io import ModelConstantsWarning

    with pytest.warns(ModelConstantsWarning, match="rest_letters_alike=True"):
        outside = load_model(tmp_path / "a").learner
    assert outside.variants_ == alike.variants_ and outside.keywords_ == alike.keywords_
    meta = json.loads((tmp_path / "a" / "model.json").read_text())
    assert meta["fit"]["rest_letters"] == list(alike.rest_letters_)
    meta["fit"]["rest_letters"] = [alike.model_.n_states]  # an edited file
    (tmp_path / "a" / "model.json").write_text(json.dumps(meta))
    with mock.patch.object(pipeline, "REST_LETTERS_ALIKE", True):
        with pytest.raises(ModelFileError, match="fit.rest_letters"):
            load_model(tmp_path / "a")


# --------------------------------------------------------------------------- noise floor


def test_still_noise_is_the_trims_share_of_the_peak_speed_per_channel():
    from keymotion.movement import still_noise

    rng = np.random.default_rng(2)
    sessions = [np.cumsum(rng.normal(0, 3.0, (200, 3)), axis=0) for _ in range(5)]
    peaks = [np.percentile(movement_speed(X, 5), 99) for X in sessions]
    assert still_noise(sessions, 0.05) == pytest.approx(0.05 * np.median(peaks) / np.sqrt(3))
    # in the data's units: millimetres -> metres scales it by 1/1000
    assert still_noise([X / 1000 for X in sessions], 0.05) == pytest.approx(
        still_noise(sessions, 0.05) / 1000
    )
    assert still_noise([np.zeros((30, 2))], 0.1) == 0.0
    with pytest.raises(InvalidInputError, match="session 1 contains NaN"):
        still_noise([sessions[0], np.full((10, 3), np.nan)], 0.05)
    with pytest.raises(InvalidInputError, match="same channels"):
        still_noise([sessions[0], sessions[1][:, :2]], 0.05)
    with pytest.raises(InvalidInputError, match="sessions is empty"):
        still_noise([], 0.05)
    with pytest.raises(InvalidInputError, match="fraction must be in"):
        still_noise(sessions, 1.5)


def test_learner_noise_floor_auto_is_fitted_passed_on_and_saved(tmp_path):
    from keymotion.movement import still_noise
    from keymotion.pipeline import method_settings
    from keymotion.tutor import SimulatedTutor

    tutor = SimulatedTutor(noise_mm=0.0)
    recordings = tutor.record_sessions(np.random.default_rng(0), n_per_topic=2, duration_s=12.0)
    sessions = [r.X for r in recordings]
    settings = method_settings("keymotion-positions", n_iter=10, n_init=1, random_state=0)
    auto = KeyMotionLearner(**{**settings, "noise_floor": "auto"}).fit(sessions)
    assert auto.noise_floor_ == pytest.approx(still_noise(sessions, 0.05, 5))
    assert 0.3 < auto.noise_floor_ < 1.5  # 5 % of a hand's peak speed, in mm per channel
    assert auto.model_.noise_floor == auto.noise_floor_
    # the model reckons with it: no state's noise below the floor's variance
    assert np.linalg.eigvalsh(auto.model_.params_.Q).min() >= auto.noise_floor_**2 - 1e-9
    assert settings["noise_floor"] == "auto"  # keymotion-positions' default since 2026-12-25
    plain = KeyMotionLearner(**{**settings, "noise_floor": None}).fit(sessions)
    assert plain.noise_floor_ is None and plain.model_.noise_floor is None
    assert not np.allclose(plain.model_.params_.Q, auto.model_.params_.Q)
    given = KeyMotionLearner(**{**settings, "noise_floor": 0.8}).fit(sessions)
    assert given.noise_floor_ == 0.8 == given.model_.noise_floor
    with pytest.raises(InvalidInputError, match="noise_floor='auto' .* needs trim"):
        KeyMotionLearner(**{**settings, "noise_floor": "auto", "trim": None, "join_repeats": False,
                            "joined_motions": False, "bouts": False, "merge_shapes": False,
                            "split_rest": 0, "align": False}).fit(sessions)  # fmt: skip
    with pytest.raises(InvalidInputError, match="noise_floor must be None or a finite number"):
        KeyMotionLearner(**{**settings, "noise_floor": -1.0}).fit(sessions)
    # bad sessions are refused as without the floor, before it is measured on them
    with pytest.raises(InvalidTypeError, match="Session 1 has dtype"):
        KeyMotionLearner(**{**settings, "noise_floor": "auto"}).fit([sessions[0], [["a"]]])
    # saved and loaded: the setting and the fitted floor; recognition as fitted
    save_learner(auto, tmp_path / "m")
    back = load_model(tmp_path / "m").learner
    assert back.noise_floor == "auto" and back.noise_floor_ == auto.noise_floor_
    assert back.recognize(sessions[1]) == auto.recognize(sessions[1])
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    assert meta["learner"]["noise_floor"] == "auto"
    for bad in (-1.0, "0.5", True):
        meta["fit"]["noise_floor"] = bad
        (tmp_path / "m" / "model.json").write_text(json.dumps(meta))
        with pytest.raises(ModelFileError, match="fit.noise_floor"):
            load_model(tmp_path / "m")


def test_rest_posture_anchors_at_long_rests_and_interpolates_between():
    from keymotion.movement import rest_posture

    rng = np.random.default_rng(0)

    def still(at, n):
        return at + rng.normal(0.0, 0.2, (n, 2))

    pause = np.repeat([[50.0, 25.0]], 8, axis=0)  # a pause inside the movement: no anchor
    move = np.r_[np.linspace([0.0, 0.0], [50.0, 25.0], 10), pause,
                 np.linspace([50.0, 25.0], [100.0, 50.0], 10)]  # fmt: skip
    X = np.vstack([still(np.zeros(2), 40), move, still(np.array([100.0, 50.0]), 40)])
    posture = rest_posture(X, anchor=25)
    assert np.abs(posture[:15] - X[:40].mean(axis=0)).max() < 0.3
    assert np.abs(posture[-15:] - X[-40:].mean(axis=0)).max() < 0.3
    middle = posture[25:-25, 0]
    assert np.all(np.diff(middle) >= 0) and np.ptp(np.diff(middle)) < 1e-9  # one straight line
    # every frame is the interpolation of the anchors: shifting X shifts the posture
    np.testing.assert_allclose(rest_posture(X + 7.0, 25), posture + 7.0)
    # no rest long enough: the median position
    np.testing.assert_array_equal(rest_posture(move, 25), np.tile(np.median(move, 0), (28, 1)))
    for bad in (0, -3, 2.0, True):
        with pytest.raises(InvalidInputError, match="anchor must be an integer"):
            rest_posture(X, bad)
    with pytest.raises(InvalidInputError, match=r"shape \(T, D\)"):
        rest_posture(X[:, 0], 25)
