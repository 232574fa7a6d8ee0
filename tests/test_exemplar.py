"""Key motions performed as their most typical recorded occurrence (perform="exemplar")."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from keymotion import KeyMotionLearner
from keymotion.alignment import MAX_TEMPLATE, key_motion_template, medoid_occurrence
from keymotion.errors import InvalidInputError
from keymotion.evaluation import dtw_distance
from keymotion.motion import KeyMotion, exemplar_motion, rollout


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.integers(0, 40), min_size=3, max_size=3),
    st.lists(st.tuples(st.integers(0, 2), st.integers(0, 35), st.integers(1, 8)), max_size=7),
    st.integers(0, 2**31 - 1),
)
def test_the_medoid_occurrence_is_the_least_summed_distance_by_brute_force(lengths, raw, seed):
    rng = np.random.default_rng(seed)
    sessions = [rng.normal(size=(n + 9, 2)).cumsum(axis=0) for n in lengths]
    starts = [(d, min(a, len(sessions[d]) - 1), w) for d, a, w in raw]
    spans = sorted({(d, a, min(a + w, len(sessions[d]))) for d, a, w in starts})
    usable = [s for s in spans if s[2] - s[1] >= 2]
    got = medoid_occurrence(sessions, spans)
    centred = medoid_occurrence(sessions, spans, centred=True)
    if not usable:
        assert got is None and centred is None
        return
    segs = [sessions[d][a:b] for d, a, b in usable]
    sums = [sum(dtw_distance(x, y) for y in segs) for x in segs]
    assert got == usable[int(np.argmin(sums))]  # ties: the earliest
    shapes = [x - x.mean(axis=0) for x in segs]
    sums = [sum(dtw_distance(x, y) for y in shapes) for x in shapes]
    assert centred == usable[int(np.argmin(sums))]
    template = key_motion_template(sessions, spans)
    if len(usable) < 2:
        assert template is None  # a template needs something to compare
    else:
        np.testing.assert_array_equal(template, sessions[got[0]][got[1] : got[2]])


def test_at_most_max_template_occurrences_are_compared_evenly_spaced():
    X = np.sin(np.linspace(0, 60, 2000))[:, None]
    spans = [(0, 10 * i, 10 * i + 8) for i in range(150)]
    got = medoid_occurrence([X], spans)
    picks = np.unique(np.linspace(0, 149, MAX_TEMPLATE).round()).astype(int)
    segs = [X[spans[i][1] : spans[i][2]] for i in picks]
    sums = [sum(dtw_distance(x, y) for y in segs) for x in segs]
    assert got == spans[picks[int(np.argmin(sums))]]


def test_the_exemplar_is_the_typical_shape_wherever_the_person_stood():
    # Four recordings of a ramp, one of them a ramp half as far; the person stood 10
    # units further along in two of them. Frames as recorded, the half ramp lies
    # nearest the others on average; as shapes, a whole ramp is typical.
    ramp, half = np.arange(8.0), np.arange(8.0) / 2
    sessions = [np.c_[ramp], np.c_[ramp + 10], np.c_[half + 5], np.c_[ramp + 10], np.c_[ramp]]
    spans = [(d, 0, 8) for d in range(5)]
    assert medoid_occurrence(sessions, spans) == (2, 0, 8)
    e = exemplar_motion(_motion(), sessions, spans)
    assert e.exemplar == medoid_occurrence(sessions, spans, centred=True) != (2, 0, 8)
    np.testing.assert_array_equal(e.trajectory, sessions[e.exemplar[0]][:8])  # as recorded


def _motion(n_channels=1):
    return KeyMotion(
        letters=(0, 1),
        durations=np.array([2, 3]),
        start=np.zeros((1, n_channels)),
        trajectory=np.zeros((6, n_channels)),
        n_occurrences=4,
    )


def test_the_exemplar_is_the_recorded_medoid_and_the_rollout_stays_described():
    # Three ramps of different speeds and a flat stretch: the middle-speed ramp is typical.
    X = np.r_[np.arange(6.0), np.zeros(3), np.arange(0, 6, 1.2), np.zeros(3), np.arange(0, 6, 0.8),
              np.zeros(4)][:, None]  # fmt: skip
    spans = [(0, 0, 6), (0, 9, 14), (0, 17, 25), (0, 25, 29)]
    m = _motion()
    e = exemplar_motion(m, [X], spans)
    assert e.source == "exemplar" and e.exemplar == (0, 9, 14)
    d, a, b = e.exemplar
    np.testing.assert_array_equal(e.trajectory, X[a:b])
    assert e.trajectory is not X and not np.shares_memory(e.trajectory, X)
    assert e.letters == m.letters and e.n_occurrences == m.n_occurrences
    np.testing.assert_array_equal(e.durations, m.durations)
    assert m.source == "rollout" and m.exemplar is None  # the input is not changed
    # Nothing of two frames: nothing to perform but the rollout.
    assert exemplar_motion(m, [X], [(0, 3, 4), (0, 7, 8)]) is m


def test_exemplar_errors_name_the_bad_span():
    X = np.zeros((10, 1))
    with pytest.raises(InvalidInputError, match=r"\(0, 5, 99\)"):
        exemplar_motion(_motion(), [X], [(0, 5, 99)])


@pytest.fixture(scope="module")
def held_out():
    from keymotion.tutor import SimulatedTutor, held_out_vocabulary

    tutor = SimulatedTutor(vocabulary=held_out_vocabulary())
    return [r.X for r in tutor.record_sessions(np.random.default_rng(1), n_per_topic=3)]


@pytest.fixture(scope="module")
def pair(held_out):
    # without the shape merge, whose key motions perform their own keyword's exemplar, and
    # the occurrences as read (verify_shape: tests/test_bouts.py), those the medoid is of,
    # and nothing split (the rollout splits nothing: each side performs its exemplar)
    kwargs = dict(random_state=0, n_init=1, merge_shapes=False, verify_shape=None)
    kwargs.update(split_shapes=None, average_exemplar=False)  # the recorded medoid performed
    rolled = KeyMotionLearner.from_method("keymotion-positions", perform="rollout", **kwargs)
    shown = KeyMotionLearner.from_method("keymotion-positions", **kwargs)
    return rolled.fit(held_out), shown.fit(held_out)


def test_the_shape_merge_finds_the_same_key_motions_whatever_is_performed(held_out, pair):
    # the rollout has no check, splits nothing and averages nothing
    kwargs = dict(random_state=0, n_init=1, verify_shape=None, split_shapes=None)
    kwargs["average_exemplar"] = False
    rolled = KeyMotionLearner.from_method("keymotion-positions", perform="rollout", **kwargs)
    shown = KeyMotionLearner.from_method("keymotion-positions", **kwargs)
    rolled.fit(held_out)
    shown.fit(held_out)
    assert rolled.merge_shapes and shown.merge_shapes
    assert len(shown.keywords_) < len(pair[1].keywords_), "some are one shape here"
    # shapes are compared on the exemplars, not on what the robot performs
    assert shown.keywords_ == rolled.keywords_ and shown.merged_ == rolled.merged_
    assert shown.occurrences_ == rolled.occurrences_
    for kw in shown.keywords_:
        assert rolled.motion(kw).source == "rollout"
        assert shown.motion(kw).exemplar == pair[1].motion(kw).exemplar  # its own keyword's


def test_the_learner_performs_the_medoid_of_its_aligned_occurrences(held_out, pair):
    rolled, shown = pair
    assert shown.perform == "exemplar" and rolled.perform == "rollout"
    assert shown.keywords_ == rolled.keywords_ and shown.occurrences_ == rolled.occurrences_
    assert shown.keywords_
    for kw in shown.keywords_:
        m, r = shown.motion(kw), rolled.motion(kw)
        spans = [(o.session, o.start, o.stop) for o in shown.occurrences_[kw]]
        assert m.source == "exemplar"
        assert m.exemplar == medoid_occurrence(held_out, spans, centred=True)
        assert m.exemplar in spans
        d, a, b = m.exemplar
        np.testing.assert_array_equal(m.trajectory, held_out[d][a:b])
        # letters, durations and start are the rollout's: the paper's motion comes back
        assert r.source == "rollout" and m.letters == r.letters
        np.testing.assert_array_equal(
            rollout(shown.model_.params_, m.letters, m.durations, m.start), r.trajectory
        )


def test_the_keyword_record_names_the_performed_occurrence(pair):
    from keymotion.io import keywords_record

    rolled, shown = pair
    rows = keywords_record(shown)["keywords"]
    assert len(rows) == len(shown.keywords_)
    for row, kw in zip(rows, shown.keywords_, strict=True):
        d, a, b = shown.motion(kw).exemplar
        assert row["exemplar"] == {"session": d, "start": a, "stop": b}
        assert row["exemplar"] in row["occurrences"]
    assert all("exemplar" not in row for row in keywords_record(rolled)["keywords"])


def test_perform_must_be_named(held_out):
    with pytest.raises(InvalidInputError, match="perform must be one of 'rollout', 'exemplar', "
                       "got 'replay'"):  # fmt: skip
        KeyMotionLearner(perform="replay").fit(held_out[:2])


def test_an_exemplar_model_round_trips_and_forged_exemplars_are_refused(
    tmp_path, held_out, pair, forge_model
):
    from keymotion.io import ModelFileError, load_model, save_learner

    _, a = pair
    save_learner(a, tmp_path / "m", data=held_out)
    b = load_model(tmp_path / "m").learner
    assert b.perform == "exemplar"
    for kw in a.keywords_:
        assert (b.motion(kw).source, b.motion(kw).exemplar) == ("exemplar", a.motion(kw).exemplar)
        np.testing.assert_array_equal(b.motion(kw).trajectory, a.motion(kw).trajectory)
    assert json.loads((tmp_path / "m" / "model.json").read_text())["learner"]["perform"] == (
        "exemplar"
    )

    def moved(arrays):  # the exemplar moved one frame: no longer an occurrence
        arrays["kw_exemplar"][0, 1:] += 1

    forge_model(tmp_path / "m", moved)
    with pytest.raises(ModelFileError, match="which are not in one of its occurrences"):
        load_model(tmp_path / "m")
    save_learner(a, tmp_path / "m2", data=held_out)

    def missing(arrays):
        del arrays["kw_exemplar"]

    forge_model(tmp_path / "m2", missing)
    with pytest.raises(ModelFileError, match="kw_exemplar is missing"):
        load_model(tmp_path / "m2")
    save_learner(a, tmp_path / "m3", data=held_out)

    def longer(arrays):  # the stored frames no longer fit the span
        arrays["kw_exemplar"][0, 2] += 1

    forge_model(tmp_path / "m3", longer)
    with pytest.raises(ModelFileError, match="wrong length"):
        load_model(tmp_path / "m3")


def test_a_model_without_perform_loads_as_a_rollout(tmp_path, held_out, pair, forge_model):
    from keymotion.io import ModelFileError, load_model, save_learner

    rolled, _ = pair
    save_learner(rolled, tmp_path / "m", data=held_out)
    path = tmp_path / "m" / "model.json"
    meta = json.loads(path.read_text())
    del meta["learner"]["perform"]  # a file written before perform existed
    path.write_text(json.dumps(meta))
    b = load_model(tmp_path / "m").learner
    assert b.perform == "rollout"
    assert all(m.source == "rollout" and m.exemplar is None for m in b.motions_.values())
    meta["learner"]["perform"] = "replay"  # an edited file
    path.write_text(json.dumps(meta))
    with pytest.raises(ModelFileError, match="perform='replay' is not one of"):
        load_model(tmp_path / "m")


def test_the_report_and_figure_show_the_exemplar(tmp_path, held_out, pair):
    import matplotlib

    matplotlib.use("Agg")
    from keymotion.io import load_model, save_learner
    from keymotion.plotting import plot_keyword_motion
    from keymotion.report import render_report

    _, a = pair
    save_learner(a, tmp_path / "m", data=held_out)
    text = render_report(load_model(tmp_path / "m"), max_keywords=len(a.keywords_))
    assert text.count("The robot performs its most typical occurrence") == len(a.keywords_)
    kw = a.keywords_[0]
    fig = plot_keyword_motion(a.motion(kw), [held_out[0][:20]])
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "performed: its most typical occurrence" in labels
    assert not any(t.startswith("generated") for t in labels)


# ------------------------------------------------------- the exemplar averaged (DBA)


def _dtw_path_by_hand(a, b):
    """The least-cost DTW path by the full recursion, ties as _dtw_path breaks them."""
    n, m = len(a), len(b)
    C = np.full((n + 1, m + 1), np.inf)
    C[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            C[i, j] = np.linalg.norm(a[i - 1] - b[j - 1]) + min(
                C[i - 1, j - 1], C[i - 1, j], C[i, j - 1]
            )
    path, i, j = [], n, m
    while i > 0 and j > 0:
        path.append((i - 1, j - 1))
        best = min(C[i - 1, j - 1], C[i - 1, j], C[i, j - 1])
        i, j = (
            (i - 1, j - 1)
            if best == C[i - 1, j - 1]
            else (i - 1, j)
            if best == C[i - 1, j]
            else (i, j - 1)
        )
    return C[n, m], path[::-1]


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 9), st.integers(1, 9), st.integers(0, 2**31 - 1))
def test_the_dtw_path_is_the_least_cost_path(n, m, seed):
    from keymotion.motion import _dtw_path

    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(n, 2)), rng.normal(size=(m, 2))
    i, j = _dtw_path(a, b)
    cost, path = _dtw_path_by_hand(a, b)
    assert list(zip(i.tolist(), j.tolist(), strict=True)) == path
    assert (i[0], j[0], i[-1], j[-1]) == (0, 0, n - 1, m - 1)
    assert np.all(np.diff(i) >= 0) and np.all(np.diff(j) >= 0)
    assert np.linalg.norm(a[i] - b[j], axis=1).sum() == pytest.approx(cost)


def test_dtw_average_averages_out_noise_and_keeps_the_timing():
    from keymotion.motion import dtw_average

    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.0, 40)
    shape = np.c_[100 * np.sin(np.pi * t), 50 * t]
    noisy = [shape + rng.normal(0.0, 4.0, shape.shape) for _ in range(30)]
    avg = dtw_average(noisy[0], noisy)
    assert avg.shape == shape.shape
    error = np.sqrt(np.mean((avg - shape) ** 2))
    assert error < 0.5 * np.sqrt(np.mean((noisy[0] - shape) ** 2))  # 4 mm -> under 2
    # identical series are their own average; the length is the start's
    assert np.allclose(dtw_average(shape, [shape, shape]), shape)
    assert dtw_average(shape[:25], noisy).shape == (25, 2)
    with pytest.raises(InvalidInputError, match="series must be one or more arrays"):
        dtw_average(shape, [np.zeros((5, 3))])


def test_the_averaged_exemplar_is_the_medoid_span_with_less_noise(tmp_path):
    from keymotion.io import load_model, save_learner
    from keymotion.pipeline import method_settings
    from keymotion.tutor import SimulatedTutor

    tutor = SimulatedTutor(noise_mm=3.0)
    recs = tutor.record_sessions(np.random.default_rng(0), n_per_topic=3)
    data = [r.X for r in recs]
    settings = method_settings("keymotion-positions", n_init=1, n_iter=10)
    settings["average_exemplar"] = False
    plain = KeyMotionLearner(**settings, random_state=0).fit(data)
    averaged = KeyMotionLearner(**{**settings, "average_exemplar": True}, random_state=0).fit(data)
    assert averaged.keywords_
    for motion in averaged.motions_.values():
        s, a, b = motion.exemplar
        assert motion.source == "exemplar" and len(motion.trajectory) == b - a
        recorded = data[s][a:b]
        # smoother than the recording: the frame-to-frame jitter of 3 mm noise is averaged out
        # (0.41-0.61 of the recording's here: the second difference holds the motion's own
        # curvature too, and the scaling to the medoid's size (factors 0.98-1.07) scales it)
        jitter = np.abs(np.diff(motion.trajectory, 2, axis=0)).mean()
        assert jitter < 0.65 * np.abs(np.diff(recorded, 2, axis=0)).mean()
        np.testing.assert_allclose(motion.trajectory.mean(0), recorded.mean(0), atol=1e-9)
    save_learner(averaged, tmp_path / "m", data=data)
    back = load_model(tmp_path / "m").learner
    assert back.average_exemplar
    for key, motion in averaged.motions_.items():
        np.testing.assert_array_equal(back.motions_[key].trajectory, motion.trajectory)
    assert back.recognize(data[1]) == averaged.recognize(data[1])
    assert plain.average_exemplar is False
    with pytest.raises(InvalidInputError, match="average_exemplar=True averages"):
        KeyMotionLearner(average_exemplar=True).fit(data)  # perform='rollout'


def test_an_averaged_exemplar_of_two_frame_occurrences_is_the_medoid():
    X = np.c_[np.r_[0.0, 1, 0, 2, 0, 1]]
    m = KeyMotion((0,), np.array([1]), np.zeros((1, 1)), np.zeros((2, 1)), 3)
    spans = [(0, 0, 2), (0, 2, 4), (0, 4, 6)]
    plain, averaged = exemplar_motion(m, [X], spans), exemplar_motion(m, [X], spans, average=True)
    assert averaged.exemplar == plain.exemplar
    np.testing.assert_array_equal(averaged.trajectory, plain.trajectory)


def _bump(n=40):
    t = np.linspace(0.0, 1.0, n)
    return np.c_[40 * np.sin(np.pi * t) ** 2, 20 * np.sin(2 * np.pi * t)]


def _rms(x):
    return float(np.sqrt(np.mean(np.sum((x - x.mean(0)) ** 2, axis=1))))


def test_an_averaged_exemplar_pulled_in_by_occurrences_that_cover_less_is_scaled_back(
    monkeypatch,
):
    import keymotion.motion

    # ten whole bumps and three that cover only its first third: warped onto the
    # medoid (a whole one), the partial ones pull the mean towards the bump's centre
    rng = np.random.default_rng(3)
    shape = _bump()
    pieces = [shape + rng.normal(0, 0.5, shape.shape) for _ in range(10)]
    pieces += [shape[:14] + rng.normal(0, 0.5, (14, 2)) for _ in range(3)]
    X = np.concatenate(pieces)
    bounds = np.cumsum([0] + [len(p) for p in pieces])
    spans = [(0, int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
    m = KeyMotion((0,), np.array([40]), np.zeros((1, 2)), np.zeros((3, 2)), 40)
    medoid = exemplar_motion(m, [X], spans).trajectory
    assert len(medoid) == 40  # a whole bump
    sized = exemplar_motion(m, [X], spans, average=True).trajectory
    monkeypatch.setattr(keymotion.motion, "SIZED_AVERAGE", False)
    unsized = exemplar_motion(m, [X], spans, average=True).trajectory
    monkeypatch.setattr(keymotion.motion, "AVERAGE_STATISTIC", "median")
    median = exemplar_motion(m, [X], spans, average=True).trajectory

    def error(x):  # from the noise-free bump, both centred
        return _rms((x - x.mean(0)) - (shape - shape.mean(0)))

    assert _rms(unsized) < 0.85 * _rms(shape)  # 16.6 against 20.0
    assert abs(_rms(sized) - _rms(medoid)) < 0.5 * abs(_rms(unsized) - _rms(medoid))
    # the scaling gives the size back, not the shape; the median keeps both
    assert error(sized) > 5.0 and error(median) < 1.0  # 0.5 mm of noise per axis
    for x in (sized, unsized, median):
        np.testing.assert_allclose(x.mean(0), medoid.mean(0), atol=1e-9)


def test_an_averaged_exemplar_is_scaled_by_the_least_squares_factor_onto_the_medoid():
    from keymotion.motion import dtw_average

    rng = np.random.default_rng(4)
    shape = _bump()
    pieces = [shape + rng.normal(0, 4.0, shape.shape) for _ in range(20)]
    X = np.concatenate(pieces)
    spans = [(0, 40 * i, 40 * (i + 1)) for i in range(20)]
    m = KeyMotion((0,), np.array([40]), np.zeros((1, 2)), np.zeros((3, 2)), 40)
    medoid = exemplar_motion(m, [X], spans).trajectory
    robust = exemplar_motion(m, [X], spans, average=True).trajectory
    b = medoid - medoid.mean(0)
    a = dtw_average(b, [p - p.mean(0) for p in pieces])
    a -= a.mean(0)
    factor = np.sum(a * b) / np.sum(a * a)
    np.testing.assert_allclose(robust - robust.mean(0), factor * a)
    # the factor does not inflate the average with the medoid's noise (4 mm per axis)
    assert 0.95 < factor < 1.05 and _rms(medoid) > 1.02 * _rms(shape)
    assert _rms(robust) < _rms(medoid)


def test_dtw_average_median_ignores_a_minority_and_refuses_other_statistics():
    from keymotion.motion import dtw_average

    shape = _bump()
    odd = [shape[:10], shape[:12]]  # two of five cover the first quarter only
    median = dtw_average(shape, [shape, shape, shape, *odd], statistic="median")
    np.testing.assert_allclose(median, shape)
    mean = dtw_average(shape, [shape, shape, shape, *odd])
    assert np.abs(mean - shape).max() > 5.0
    with pytest.raises(InvalidInputError, match="statistic must be 'mean' or 'median'"):
        dtw_average(shape, [shape], statistic="trimmed")
