"""The simulated person: minimum-jerk motion, sessions, judging and reacting."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
import pytest

from keymotion.errors import InvalidInputError, InvalidTypeError
from keymotion.tutor import (
    VOCABULARIES,
    Gesture,
    Recording,
    SimulatedTutor,
    Vocabulary,
    alternative_vocabulary,
    minimum_jerk,
    paper_vocabulary,
)

VOCABS = VOCABULARIES


@pytest.fixture(scope="module")
def tutor() -> SimulatedTutor:
    return SimulatedTutor()


@pytest.fixture(scope="module")
def sessions(tutor: SimulatedTutor) -> list[Recording]:
    return tutor.record_sessions(np.random.default_rng(2008))


def stretch(P: np.ndarray, factor: float) -> np.ndarray:
    """Resample a trajectory to ``factor`` times as many frames (slower if > 1)."""
    t = np.arange(len(P))
    tn = np.linspace(0, len(P) - 1, max(2, int(round(len(P) * factor))))
    return np.stack([np.interp(tn, t, P[:, k]) for k in range(3)], axis=1)


def cut_by_path(P: np.ndarray, fraction: float) -> np.ndarray:
    """The first part of a (noise-free) path covering ``fraction`` of its length."""
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    return P[: int(np.searchsorted(arc, fraction * arc[-1])) + 1]


# ----------------------------------------------------------------- minimum jerk


def test_minimum_jerk_ends_at_rest_at_the_via_points():
    a, b = np.array([300.0, 0.0, 100.0]), np.array([300.0, 50.0, 350.0])
    n = 2001
    X = minimum_jerk(a, b, n)
    dt = 1.0 / (n - 1)
    np.testing.assert_allclose(X[0], a)
    np.testing.assert_allclose(X[-1], b)
    v = np.diff(X, axis=0) / dt
    acc = np.diff(X, 2, axis=0) / dt**2
    peak_v = np.abs(v).max()
    assert peak_v == pytest.approx(1.875 * np.abs(b - a).max(), rel=1e-3)  # 15/8 |b-a| / T
    for end in (0, -1):
        assert np.abs(v[end]).max() < 1e-4 * peak_v
        assert np.abs(acc[end]).max() < 1e-2 * np.abs(acc).max()


def test_minimum_jerk_progress_is_monotone_and_symmetric():
    X = minimum_jerk([0.0], [1.0], 101)[:, 0]
    assert np.all(np.diff(X) > 0)
    np.testing.assert_allclose(X + X[::-1], 1.0, atol=1e-12)
    assert X[50] == pytest.approx(0.5)


def test_gesture_template_visits_its_via_points():
    square = paper_vocabulary()["square"]
    g = Gesture("square", square.via_points, 0.4)  # segments of exactly 10 frames
    path = g.template(rate=25.0)
    np.testing.assert_allclose(path[0], 0.0)
    ends = np.round(np.cumsum(g.segment_durations) * 25.0).astype(int)
    np.testing.assert_allclose(path[ends], g.via_points, atol=1e-9)
    # Zero velocity at every via-point of the template (finely sampled).
    fine = g.template(rate=1000.0)
    ends = np.round(np.cumsum(g.segment_durations) * 1000.0).astype(int)
    step = np.linalg.norm(np.diff(fine, axis=0), axis=1)
    assert np.all(step[ends[:-1]] < 1e-3 * step.max())
    assert np.all(step[ends - 1] < 1e-3 * step.max())
    # Segment ends between frames: the nearest frame is within a fraction of a mm.
    path = square.template(rate=25.0)
    ends = np.round(np.cumsum(square.segment_durations) * 25.0).astype(int)
    np.testing.assert_allclose(path[ends], square.via_points, atol=0.1)


def test_gesture_broadcasts_a_single_duration_and_is_read_only():
    g = Gesture("lift", [[0, 0, 100], [0, 0, 0]], 0.5, meaningful=True)
    assert g.segment_durations.tolist() == [0.5, 0.5]
    assert g.returns_to_start and g.duration_s == pytest.approx(1.0)
    with pytest.raises(ValueError):
        g.via_points[0, 0] = 1.0
    g2 = dataclasses.replace(g, name="lift2")
    assert g2.name == "lift2" and g2.meaningful


# -------------------------------------------------------------------- sessions


def test_same_seed_same_sessions_different_seed_different(tutor):
    a = tutor.record_sessions(np.random.default_rng(1), n_per_topic=2)
    b = tutor.record_sessions(np.random.default_rng(1), n_per_topic=2)
    c = tutor.record_sessions(np.random.default_rng(2), n_per_topic=2)
    for ra, rb in zip(a, b, strict=True):
        np.testing.assert_array_equal(ra.X, rb.X)
        np.testing.assert_array_equal(ra.labels, rb.labels)
        assert ra.spans == rb.spans
    assert not np.allclose(a[0].X, c[0].X)


def test_record_sessions_follows_the_paper(tutor, sessions):
    assert len(sessions) == 21
    names = tutor.vocabulary.names
    ud, sq = names.index("up-down"), names.index("square")
    meaningless = {names.index(n) for n in tutor.vocabulary.meaningless_names}
    for i, r in enumerate(sessions):
        assert r.X.shape == (500, 3) and r.labels.shape == (500,)
        assert np.all(np.isfinite(r.X))
        assert r.rate == 25.0 and r.names == names
        present = set(np.unique(r.labels).tolist()) - {-1}
        if i < 7:
            assert r.topic == "up-down" and present == {ud}
        elif i < 14:
            assert r.topic == "square" and present == {sq}
        else:
            assert r.topic == "mixed"
        # Several repetitions separated by rests, the hand near the base at rest.
        assert len(r.spans) >= 3
        rest = r.X[r.labels == -1]
        assert np.all(np.abs(rest - tutor.base).max(axis=0) < 80.0)
    mixed = set().union(*(set(np.unique(r.labels).tolist()) for r in sessions[14:]))
    assert {ud, sq} <= mixed and mixed & meaningless


def test_spans_agree_with_labels(sessions):
    for r in sessions:
        rebuilt = np.full(r.n_frames, -1)
        previous_stop = 0
        for name, start, stop in r.spans:
            assert previous_stop <= start < stop <= r.n_frames
            rebuilt[start:stop] = r.names.index(name)
            previous_stop = stop
        np.testing.assert_array_equal(rebuilt, r.labels)
        flags = np.array([n in ("up-down", "square") for n in r.names] + [False])
        np.testing.assert_array_equal(r.meaningful, flags[r.labels])


def test_gestures_are_big_and_rests_are_small(tutor, sessions):
    r = sessions[0]
    for _, start, stop in r.spans:
        rise = r.X[start:stop, 2].max() - r.X[start, 2]
        assert 150.0 < rise < 350.0
    # At rest the camera sees sensor noise, tremor and slow sway: mm, not cm.
    rest = r.labels == -1
    step = np.linalg.norm(np.diff(r.X, axis=0), axis=1)[rest[1:] & rest[:-1]]
    assert 0.5 < np.median(step) < 8.0


def test_hand_path_is_continuous_without_sensor_noise():
    quiet = SimulatedTutor(noise_mm=0.0, tremor_mm=0.0)
    r = quiet.record_session(["up-down", "square", "push"], np.random.default_rng(4))
    step = np.linalg.norm(np.diff(r.X, axis=0), axis=1)
    # Peak speed of a 250 mm min-jerk stroke in >= 0.6 s is < 35 mm per frame.
    assert step.max() < 35.0
    for _, start, stop in r.spans:
        if start > 0:
            assert step[start - 1] < 5.0  # gesture starts where the rest left off
        if stop < r.n_frames:
            assert step[stop - 1] < 5.0


def test_record_session_topics_and_length(tutor):
    rng = np.random.default_rng(7)
    r = tutor.record_session({"push": 1.0, "square": 0.0}, rng, duration_s=12.0)
    assert r.n_frames == 300 and r.duration_s == pytest.approx(12.0)
    assert {s[0] for s in r.spans} == {"push"} and r.topic == "mixed"
    assert r.count("push") == len(r.spans)
    fast = SimulatedTutor(rate=50.0)
    assert fast.record_session("up-down", rng, duration_s=4.0).n_frames == 200


def test_generation_is_fast(tutor):
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    tutor.record_sessions(rng)
    assert time.perf_counter() - t0 < 1.0


def test_perform_starts_near_start(tutor):
    rng = np.random.default_rng(3)
    X = tutor.perform("square", rng, start=[0.0, 0.0, 0.0])
    assert np.linalg.norm(X[0]) < 10.0 and np.linalg.norm(X[-1]) < 30.0
    assert 150.0 < X[:, 0].max() < 260.0 and 150.0 < X[:, 2].max() < 260.0


# ---------------------------------------------------------------------- judge


@pytest.mark.parametrize("vocab", list(VOCABS))
def test_judge_recognises_the_tutors_own_gestures(vocab):
    tutor = SimulatedTutor(VOCABS[vocab]())
    rng = np.random.default_rng(11)
    for name in tutor.vocabulary.meaningful_names:
        verdicts = [tutor.judge(tutor.perform(name, rng)) for _ in range(100)]
        assert verdicts.count(name) >= 95, (name, verdicts)


@pytest.mark.parametrize("vocab", list(VOCABS))
def test_judge_ignores_meaningless_gestures_rests_and_jitter(vocab):
    tutor = SimulatedTutor(VOCABS[vocab]())
    rng = np.random.default_rng(12)
    for name in tutor.vocabulary.meaningless_names:
        verdicts = [tutor.judge(tutor.perform(name, rng)) for _ in range(60)]
        assert verdicts.count(None) >= 57, (name, verdicts)
    rests = [tutor.judge(tutor.base + rng.normal(0.0, 1.5, (100, 3))) for _ in range(60)]
    walks = [tutor.judge(np.cumsum(rng.normal(0.0, 3.0, (100, 3)), axis=0)) for _ in range(60)]
    idles = [tutor.judge(tutor.idle(rng)) for _ in range(60)]
    for verdicts in (rests, walks, idles):
        assert verdicts.count(None) >= 57


# Not "held-out": its beckon is short (four 0.3 s strokes), and 10 frames off its end
# take its last stroke back, which the judge rightly refuses.
@pytest.mark.parametrize("vocab", ["paper", "alternative"])
def test_judge_accepts_imperfect_versions(vocab):
    tutor = SimulatedTutor(VOCABS[vocab]())
    rng = np.random.default_rng(13)
    for name in tutor.vocabulary.meaningful_names:
        template = tutor.base + tutor.vocabulary[name].template(tutor.rate)
        partial = cut_by_path(template, 0.7)
        assert tutor.judge(partial + rng.normal(0.0, 1.0, partial.shape)) == name
        for factor in (0.6, 1.8):
            assert tutor.judge(stretch(template, factor)) == name
        assert tutor.judge(tutor.base + 0.65 * (template - tutor.base)) == name
        # A lead-in and tail at rest do not matter.
        padded = np.vstack(
            [np.repeat(template[:1], 20, 0), template, np.repeat(template[-1:], 30, 0)]
        )
        assert tutor.judge(padded) == name
        # Unfinished performances: most of the frames still count.
        verdicts = [tutor.judge(tutor.perform(name, rng)[:-10]) for _ in range(40)]
        late = [
            tutor.judge((P := tutor.perform(name, rng))[: int(0.8 * len(P))]) for _ in range(40)
        ]
        assert verdicts.count(name) >= 38 and late.count(name) >= 36


def test_judge_rejects_half_an_up_down_and_tiny_copies(tutor):
    template = tutor.base + tutor.vocabulary["up-down"].template(tutor.rate)
    assert tutor.judge(cut_by_path(template, 0.5)) is None  # only going up
    assert tutor.judge(tutor.base + 0.2 * (template - tutor.base)) is None  # barely moves
    sideways = template[:, [2, 1, 0]] - template[0, [2, 1, 0]] + tutor.base  # right and back
    assert tutor.judge(sideways) is None


def test_similarity_explains_the_verdict(tutor):
    rng = np.random.default_rng(14)
    sims = tutor.similarity(tutor.perform("up-down", rng))
    assert list(sims) == ["up-down", "square"]
    ud, sq = sims["up-down"], sims["square"]
    assert ud.accepted and not sq.accepted
    assert ud.distance < tutor.max_distance < sq.distance
    assert ud.coverage > 0.9 and 0.7 < ud.extent_ratio < 1.3
    still = tutor.similarity(np.tile(tutor.base, (20, 1)))["up-down"]
    assert not still.accepted and still.extent_ratio == 0.0


# ----------------------------------------------------------------- reactions


def test_react_answers_meaningful_motions_with_up_down(tutor):
    rng = np.random.default_rng(15)
    n = round(tutor.reaction_s * tutor.rate)
    assert tutor.reaction_frames == n == 125
    for robot in ("up-down", "square"):
        for _ in range(10):
            rec = tutor.react_recording(tutor.perform(robot, rng), rng)
            assert rec.X.shape == (n, 3) and rec.topic == "reaction"
            assert [s[0] for s in rec.spans] == ["up-down"]
            _, start, stop = rec.spans[0]
            assert 0.3 * tutor.rate - 1 <= start <= 1.0 * tutor.rate + 1
            assert stop < n  # the whole answer fits into the window
    assert tutor.react(tutor.perform("up-down", rng), rng).shape == (n, 3)


def test_react_ignores_rest_and_meaningless_motions(tutor):
    rng = np.random.default_rng(16)
    n = tutor.reaction_frames
    fidgets = 0
    for robot in [tutor.base + rng.normal(0, 1.0, (60, 3)) for _ in range(10)] + [
        tutor.perform(name, rng) for name in tutor.vocabulary.meaningless_names for _ in range(5)
    ]:
        rec = tutor.react_recording(robot, rng)
        assert rec.X.shape == (n, 3)
        assert not rec.meaningful.any()
        assert all(s[0] in tutor.vocabulary.meaningless_names for s in rec.spans)
        fidgets += len(rec.spans)
    assert 0 < fidgets < 30  # the person still fidgets, sometimes


def test_idle_is_a_window_of_rest_and_fidgets(tutor):
    rng = np.random.default_rng(17)
    recs = [tutor.idle_recording(rng, start=tutor.base) for _ in range(40)]
    assert all(r.n_frames == tutor.reaction_frames and not r.meaningful.any() for r in recs)
    assert 5 < sum(bool(r.spans) for r in recs) < 35
    assert tutor.idle(rng).shape == (tutor.reaction_frames, 3)
    never = SimulatedTutor(fidget_prob=0.0)
    assert all(not never.idle_recording(rng).spans for _ in range(10))


def test_alternative_vocabulary_answers_with_its_first_meaningful_gesture():
    tutor = SimulatedTutor(alternative_vocabulary())
    assert tutor.response == "wave"
    rng = np.random.default_rng(18)
    sessions = tutor.record_sessions(rng, n_per_topic=2)
    assert [r.topic for r in sessions] == ["wave", "wave", "triangle", "triangle", "mixed", "mixed"]
    rec = tutor.react_recording(tutor.perform("triangle", rng), rng)
    assert [s[0] for s in rec.spans] == ["wave"]


def test_custom_vocabulary_without_fidgets():
    vocab = Vocabulary(
        (
            Gesture("circle", [[50, 0, 50], [0, 0, 100], [-50, 0, 50], [0, 0, 0]], 0.4, True),
            Gesture("lift", [[0, 0, 150], [0, 0, 0]], 0.6, True),
        )
    )
    tutor = SimulatedTutor(vocab, response="lift")
    rng = np.random.default_rng(19)
    sessions = tutor.record_sessions(rng, n_per_topic=1)
    assert [r.topic for r in sessions] == ["circle", "lift", "mixed"]
    assert tutor.judge(tutor.perform("circle", rng)) == "circle"
    assert not tutor.idle_recording(rng).spans


# ---------------------------------------------------------------- bad input


def test_unknown_gesture_names_are_named(tutor):
    rng = np.random.default_rng(0)
    with pytest.raises(InvalidInputError, match="'wave'.*up-down"):
        tutor.perform("wave", rng)
    with pytest.raises(InvalidInputError, match="'circle'"):
        tutor.record_session(["up-down", "circle"], rng)
    with pytest.raises(InvalidInputError, match="'nod'"):
        SimulatedTutor(response="nod")
    with pytest.raises(InvalidInputError, match="'nod'"):
        paper_vocabulary()["nod"]


@pytest.mark.parametrize(
    "motion, match",
    [
        (np.zeros(10), r"shape \(10,\)"),
        (np.zeros((10, 2)), r"shape \(10, 2\)"),
        (np.zeros((1, 3)), r"shape \(1, 3\)"),
        (np.where(np.arange(30).reshape(10, 3) == 7, np.nan, 0.0), r"NaN.*\[2\]"),
    ],
)
def test_bad_robot_motions_are_rejected(tutor, motion, match):
    with pytest.raises(InvalidInputError, match=match):
        tutor.judge(motion)
    with pytest.raises(InvalidInputError, match=match):
        tutor.react(motion, np.random.default_rng(0))


def test_bad_settings_are_rejected(tutor):
    rng = np.random.default_rng(0)
    with pytest.raises(InvalidInputError, match="rate.*-25"):
        SimulatedTutor(rate=-25.0)
    with pytest.raises(InvalidInputError, match="reaction_s.*0"):
        SimulatedTutor(reaction_s=0.0)
    with pytest.raises(InvalidInputError, match="duration_s.*-1"):
        tutor.record_session("up-down", rng, duration_s=-1.0)
    with pytest.raises(InvalidInputError, match="n_per_topic.*0"):
        tutor.record_sessions(rng, n_per_topic=0)
    with pytest.raises(InvalidInputError, match=r"segment_durations.*\[0.5, 0.0\]"):
        Gesture("x", [[0, 0, 1], [0, 0, 0]], [0.5, 0.0])
    with pytest.raises(InvalidInputError, match=r"shape \(2, 2\)"):
        Gesture("x", [[0, 1], [0, 0]], 0.5)
    with pytest.raises(InvalidInputError, match="duplicate.*'a'"):
        Vocabulary((Gesture("a", [[0, 0, 1]], 1.0), Gesture("a", [[0, 0, 2]], 1.0)))
    with pytest.raises(InvalidInputError, match="no meaningful"):
        SimulatedTutor(Vocabulary((Gesture("a", [[0, 0, 1]], 1.0),)))
    with pytest.raises(InvalidInputError, match="weights.*-1"):
        tutor.record_session({"up-down": -1.0}, rng)
    with pytest.raises(InvalidTypeError, match="default_rng"):
        tutor.perform("up-down", 0)  # type: ignore[arg-type]


# ------------------------------------------------------- the vocabulary files in docs/

DOC_VOCABULARIES = sorted(
    (Path(__file__).resolve().parents[1] / "docs" / "vocabularies").glob("*.toml")
)


@pytest.mark.parametrize("path", DOC_VOCABULARIES, ids=lambda p: p.stem)
def test_the_documented_vocabulary_files_are_people_who_know_their_own_gestures(path):
    import tomllib

    from keymotion.tutor import person_from_mapping

    tutor = person_from_mapping(tomllib.loads(path.read_text()), str(path))
    shares = tutor.self_recognition(np.random.default_rng(11), 50)
    assert min(shares.values()) >= 0.9, shares


def test_the_cli_guides_example_is_the_nod_file():
    docs = Path(__file__).resolve().parents[1] / "docs"
    assert (docs / "vocabularies" / "nod.toml").read_text() in (docs / "cli.md").read_text()
