"""KeyMotionLearner: the whole chain, consistent across its parts."""

from __future__ import annotations

import numpy as np
import pytest

from keymotion import KeyMotionLearner
from keymotion.datasets import make_motif_sessions
from keymotion.errors import InvalidInputError, InvalidTypeError, NotFittedError


@pytest.fixture(scope="module")
def fitted():
    data = make_motif_sessions(random_state=0)
    learner = KeyMotionLearner(n_states=10, n_iter=5, random_state=0).fit(data.sessions)
    return data, learner


def test_chain_is_consistent(fitted):
    data, learner = fitted
    ex = learner.extraction_
    assert len(learner.documents_) == len(data.sessions)
    assert learner.keywords_, "the paper's settings find at least one keyword here"
    assert set(learner.keywords_) == set(ex.keywords)
    for kw in learner.keywords_:
        entry = ex.wordlist[kw]
        assert len(kw) >= 2 and entry.df2 / len(data.sessions) < 0.4 and entry.score > -0.5
        occ = learner.occurrences_[kw]
        assert occ
        for o in occ:
            doc = learner.documents_[o.session]
            states = learner.model_.decode(data.sessions[o.session])
            # The frames of an occurrence read back exactly the keyword's letters.
            assert compress_letters(states[o.start : o.stop]) == kw
            assert 1 <= o.start < o.stop <= len(data.sessions[o.session])
            assert doc.starts[0] == 1
        motion = learner.motion(kw)
        assert motion.trajectory.shape == (1 + motion.durations.sum(), 3)
        assert motion.n_occurrences == len(occ)
        assert np.all(np.isfinite(motion.trajectory))


def compress_letters(states):
    return tuple(int(s) for i, s in enumerate(states) if i == 0 or s != states[i - 1])


def test_recognising_a_training_session_finds_its_training_occurrences(
    fitted, assert_recognizes_training
):
    data, learner = fitted
    assert_recognizes_training(learner, data.sessions)


def test_same_seed_same_keywords():
    data = make_motif_sessions(n_per_topic=3, random_state=1)
    a = KeyMotionLearner(n_states=6, n_iter=5, random_state=3).fit(data.sessions)
    b = KeyMotionLearner(n_states=6, n_iter=5, random_state=3).fit(data.sessions)
    assert a.keywords_ == b.keywords_
    assert a.documents_ == b.documents_


def test_learner_errors(fitted):
    _, learner = fitted
    with pytest.raises(InvalidInputError, match="is not a keyword"):
        learner.motion((99, 98))
    with pytest.raises(NotFittedError, match="not fitted"):
        KeyMotionLearner().recognize(np.zeros((10, 3)))
    with pytest.raises(InvalidInputError, match="fmax"):
        KeyMotionLearner(fmax=2.0).fit(make_motif_sessions(n_per_topic=1).sessions)


# --------------------------------------------------------------------------- extractor="mdl"


@pytest.fixture(scope="module")
def fitted_mdl():
    data = make_motif_sessions(random_state=0)
    learner = KeyMotionLearner(n_states=6, n_iter=10, random_state=0, extractor="mdl")
    return data, learner.fit(data.sessions)


def test_mdl_chain_is_consistent(fitted_mdl):
    from keymotion.chunking import ChunkExtraction

    data, learner = fitted_mdl
    ex = learner.extraction_
    assert isinstance(ex, ChunkExtraction)
    assert learner.keywords_ and set(learner.keywords_) == set(ex.keywords)
    for kw in learner.keywords_:
        occ = learner.occurrences_[kw]
        assert len(occ) == len(ex.occurrence_spans(kw)) >= len(ex.occurrences(kw)) >= 1
        exact = {learner.documents_[d].span(i, len(kw)) + (d,) for d, i in ex.occurrences(kw)}
        for o in occ:
            assert 1 <= o.start < o.stop <= len(data.sessions[o.session]) and o.keyword == kw
            if (o.start, o.stop, o.session) in exact:
                states = learner.model_.decode(data.sessions[o.session])
                assert compress_letters(states[o.start : o.stop]) == kw
        motion = learner.motion(kw)
        assert motion.n_occurrences == len(ex.occurrences(kw))
        assert np.all(np.isfinite(motion.trajectory))


def test_mdl_recognition_finds_the_training_occurrences(fitted_mdl):
    data, learner = fitted_mdl
    found = {
        (k, o.start, o.stop, o.keyword)
        for k in range(len(data.sessions))
        for o in learner.recognize(data.sessions[k])
    }
    train = {
        (o.session, o.start, o.stop, o.keyword) for v in learner.occurrences_.values() for o in v
    }
    assert len(found & train) >= 0.9 * len(train)
    assert len(found & train) >= 0.9 * len(found)


def test_mdl_ignores_umemura_settings_and_takes_chunker_settings():
    data = make_motif_sessions(n_per_topic=3, random_state=1)
    kw = dict(n_states=6, n_iter=5, random_state=3, extractor="mdl")
    base = KeyMotionLearner(**kw).fit(data.sessions)
    odd = KeyMotionLearner(**kw, ub=0.1, ma=50, fmax=0.01, score_min=0.0, max_n=2)
    assert odd.fit(data.sessions).keywords_ == base.keywords_
    gain = KeyMotionLearner(**kw, chunker={"criterion": "gain"}).fit(data.sessions)
    assert gain.extraction_.config.criterion == "gain"
    assert set(base.keywords_) <= set(gain.keywords_)
    assert base.extractor_config == base.extraction_.config


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"extractor": "bpe"}, InvalidInputError, "'umemura'.*'mdl'.*got 'bpe'"),
        (
            {"extractor": "mdl", "chunker": "gain"},
            InvalidTypeError,
            "chunker must be None or a dict",
        ),
        (
            {"extractor": "mdl", "chunker": {"fmax": 0.4}},
            InvalidInputError,
            "unknown setting.*fmax",
        ),
        ({"extractor": "mdl", "chunker": {"criterion": "x"}}, InvalidInputError, "criterion"),
    ],
)
def test_bad_extractor_settings(kwargs, error, match):
    learner = KeyMotionLearner(**kwargs)  # __init__ only stores
    assert learner.extractor == kwargs["extractor"]
    with pytest.raises(error, match=match):
        learner.fit(make_motif_sessions(n_per_topic=1).sessions)


def test_named_methods():
    from keymotion.pipeline import METHODS

    paper, default = KeyMotionLearner.from_method("paper"), KeyMotionLearner()
    assert METHODS["paper"]["min_state"] is None  # per-frame argmax, as the class default
    for key in set(METHODS["paper"]) - {"min_state"}:
        assert getattr(paper, key) == getattr(default, key), key  # the class defaults are SPEC's
    assert (paper.decode, paper.min_duration) == (default.decode, default.min_duration)
    km = KeyMotionLearner.from_method("keymotion", rate=25.0, random_state=3, n_states=7)
    assert (km.extractor, km.fit_transitions, km.n_states, km.random_state) == ("mdl", True, 7, 3)
    km.chunker["criterion"] = "topical"  # a copy: the table itself is not changed
    assert METHODS["keymotion"]["chunker"] == {"criterion": "gain", "phrases": True}
    assert km.transition_weight == 0.5 and km.trim is None and not km.join_repeats
    assert (km.init, km.sarm.init, paper.sarm.init) == ("windows", "windows", "random")
    assert (km.restart_criterion, paper.restart_criterion) == ("description_length", "likelihood")
    # Umemura's extractor has no code length: asking for it brings the likelihood's choice.
    um = KeyMotionLearner.from_method("keymotion", rate=25.0, extractor="umemura")
    assert um.restart_criterion == "likelihood"
    um = KeyMotionLearner.from_method(
        "keymotion", rate=25.0, extractor="umemura", restart_criterion="description_length"
    )
    with pytest.raises(InvalidInputError, match="needs extractor='mdl'"):
        um.fit(make_motif_sessions(random_state=0).sessions[:3])
    # for positions: the same method, trimmed and joined, with no prior on Z and no phrases
    pos = dict(METHODS["keymotion-positions"])
    assert (pos.pop("trim"), pos.pop("join_repeats"), pos.pop("transition_weight")) == (
        0.05,
        True,
        0.0,
    )
    assert pos.pop("chunker") == {"criterion": "gain", "phrases": False}
    assert pos.pop("group_variants") is True
    assert METHODS["keymotion"]["group_variants"] is METHODS["paper"]["group_variants"] is False
    assert pos.pop("joined_motions") is True
    assert METHODS["keymotion"]["joined_motions"] is METHODS["paper"]["joined_motions"] is False
    assert pos.pop("split_rest") == "auto"  # the rest between movements chosen from the data
    assert METHODS["keymotion"]["split_rest"] == METHODS["paper"]["split_rest"] == 0
    assert pos.pop("min_state") is None  # the tutor's strokes are shorter than 0.5 s
    assert pos.pop("align") is False  # bouts give occurrences their extent (docs/demo.md)
    assert METHODS["keymotion"]["align"] is METHODS["paper"]["align"] is False
    assert pos.pop("bouts") is True  # whole movements, one key motion each (docs/demo.md)
    assert METHODS["keymotion"]["bouts"] is METHODS["paper"]["bouts"] is False
    assert pos.pop("merge_shapes") is True  # key motions of one shape one (docs/demo.md)
    assert METHODS["keymotion"]["merge_shapes"] is METHODS["paper"]["merge_shapes"] is False
    # it compares whole movements: without them the method's shape merge is off too
    loose = KeyMotionLearner.from_method("keymotion-positions", bouts=False)
    assert not loose.merge_shapes and not loose.bouts
    assert pos.pop("verify_shape") == 2.0  # recognised where it looks like the key motion
    assert METHODS["keymotion"]["verify_shape"] is METHODS["paper"]["verify_shape"] is None
    assert pos.pop("split_shapes") == 0.5  # key motions of two shapes split (docs/demo.md)
    assert METHODS["keymotion"]["split_shapes"] is METHODS["paper"]["split_shapes"] is None
    # each side performs its own exemplar: with the rollout the method splits nothing
    rolled = KeyMotionLearner.from_method("keymotion-positions", perform="rollout")
    assert rolled.split_shapes is None and rolled.verify_shape is None
    assert pos.pop("perform") == "exemplar"  # the robot performs a recorded occurrence
    assert pos.pop("average_exemplar") is True  # averaged, scaled to the medoid (docs/demo.md)
    assert METHODS["keymotion"]["average_exemplar"] is METHODS["paper"]["average_exemplar"] is False
    assert not rolled.average_exemplar  # it averages the exemplar's occurrences
    assert pos.pop("noise_floor") == "auto"  # a noise floor under the states (docs/demo.md)
    assert METHODS["keymotion"]["noise_floor"] is METHODS["paper"]["noise_floor"] is None
    # measured from what the trim calls still: without the trim, no floor
    untrimmed = KeyMotionLearner.from_method("keymotion-positions", trim=None, join_repeats=False)
    assert untrimmed.noise_floor is None
    assert METHODS["keymotion"]["perform"] == METHODS["paper"]["perform"] == "rollout"
    assert METHODS["keymotion"]["min_state"] == 0.5
    apart = KeyMotionLearner.from_method("keymotion-positions", join_repeats=False)
    assert not apart.joined_motions  # they are learned from joined occurrences
    assert pos == {k: v for k, v in METHODS["keymotion"].items() if k in pos}
    assert set(METHODS["keymotion-positions"]) == set(METHODS["keymotion"])
    with pytest.raises(InvalidInputError, match="method must be one of"):
        KeyMotionLearner.from_method("best")


def test_a_methods_shortest_state_in_seconds_becomes_viterbi_frames_at_the_rate():
    from keymotion.pipeline import METHODS, method_settings

    for rate, frames in ((25.0, 12), (10.0, 5), (120.0, 60)):  # round(0.5 s x rate)
        km = KeyMotionLearner.from_method("keymotion", rate=rate)
        assert (km.decode, km.min_duration) == ("viterbi", frames)
    assert "min_state" in METHODS["keymotion"]  # the table itself keeps the seconds
    assert "min_state" not in method_settings("keymotion", rate=25.0)  # no constructor argument
    # The positions method and the paper decode per frame and need no rate.
    for method in ("keymotion-positions", "paper"):
        learner = KeyMotionLearner.from_method(method)
        assert (learner.decode, learner.min_duration) == ("map", 1)
    # Overrides: seconds of one's own, none, or decoding in frames instead.
    assert KeyMotionLearner.from_method("paper", rate=10.0, min_state=1.0).min_duration == 10
    for off in ({"min_state": 0}, {"min_state": None}):
        learner = KeyMotionLearner.from_method("keymotion", **off)  # no rate needed then
        assert (learner.decode, learner.min_duration) == ("map", 1)
    learner = KeyMotionLearner.from_method("keymotion", decode="viterbi", min_duration=3)
    assert (learner.decode, learner.min_duration) == ("viterbi", 3)
    assert KeyMotionLearner.from_method("keymotion", decode="map").decode == "map"
    # Asked for without the rate, or together with frames, it is refused with the fix.
    with pytest.raises(InvalidInputError, match=r"method 'keymotion' keeps every state at least "
                       r"0.5 s .* needs the frame rate: pass rate="):  # fmt: skip
        KeyMotionLearner.from_method("keymotion")
    with pytest.raises(InvalidInputError, match=r"min_state=0.3 needs the frame rate"):
        KeyMotionLearner.from_method("paper", min_state=0.3)
    with pytest.raises(InvalidInputError, match="both set the shortest state"):
        KeyMotionLearner.from_method("keymotion", rate=25.0, min_state=0.5, min_duration=3)
    with pytest.raises(InvalidInputError, match="drop decode='map'"):
        KeyMotionLearner.from_method("keymotion", rate=25.0, min_state=0.5, decode="map")
    for bad in (-0.5, "0.5", True, float("inf"), float("nan")):
        with pytest.raises(InvalidInputError, match=f"min_state must be .* got {bad!r}"):
            KeyMotionLearner.from_method("keymotion", rate=25.0, min_state=bad)
    with pytest.raises(InvalidInputError, match="rate must be a positive number"):
        KeyMotionLearner.from_method("keymotion", rate=0.0)


def test_sort_states_numbers_the_learners_letters_by_use():
    # The learner passes sort_states to its SARM (it once did not). Sorting renames the
    # letters; the renaming is read off the two models' frame-by-frame states,
    # independently of how SARM sorts. The keywords are the same words under the
    # renaming, at the same frames: the MDL chunker's result does not depend on the
    # letters' names (tests/test_chunking.py).
    sessions = make_motif_sessions(n_per_topic=2, random_state=4).sessions
    kwargs = dict(n_states=6, n_iter=15, random_state=1)
    plain = KeyMotionLearner.from_method("keymotion-positions", **kwargs, sort_states=False)
    plain.fit(sessions)
    named = KeyMotionLearner.from_method("keymotion-positions", **kwargs, sort_states=True)
    named.fit(sessions)
    a = np.concatenate([plain.model_.decode(X) for X in sessions])
    b = np.concatenate([named.model_.decode(X) for X in sessions])
    rename = dict(zip(a.tolist(), b.tolist(), strict=True))
    assert len(rename) == len(set(rename.values())) and all(
        rename[x] == y for x, y in zip(a, b, strict=True)
    )
    # letter 0 has the most posterior weight (expected frames), and so on
    assert np.all(np.diff(named.model_.state_weights_) <= 0)
    assert not np.all(np.diff(plain.model_.state_weights_) <= 0)
    assert rename != {x: x for x in rename}  # the test would show nothing otherwise
    assert plain.keywords_
    assert set(named.keywords_) == {tuple(rename[x] for x in kw) for kw in plain.keywords_}
    for kw in plain.keywords_:
        spans = [(o.session, o.start, o.stop) for o in plain.occurrences_[kw]]
        renamed = named.occurrences_[tuple(rename[x] for x in kw)]
        assert spans == [(o.session, o.start, o.stop) for o in renamed]


def test_restart_by_description_length_keeps_the_shortest_code():
    from keymotion.chunking import extract_keywords_mdl

    sessions = make_motif_sessions(n_per_topic=2, random_state=3).sessions
    kw = dict(n_states=6, n_iter=10, n_init=4, extractor="mdl", random_state=2)
    learner = KeyMotionLearner(**kw, restart_criterion="description_length").fit(sessions)
    by_ll = KeyMotionLearner(**kw).fit(sessions)
    assert by_ll.restart_description_lengths_ is None
    # Reference: every restart of the same EM run, written and chunked by hand.
    lengths = []
    for i in range(4):
        model = by_ll.model_.restart(i)
        docs = model.documents(sessions)
        lengths.append(
            extract_keywords_mdl(
                docs, config=learner.extractor_config, random_state=2
            ).description_length
        )
    np.testing.assert_allclose(learner.restart_description_lengths_, lengths)
    assert learner.model_.restart_ == int(np.argmin(lengths))
    assert learner.extraction_.description_length == min(lengths)
    np.testing.assert_array_equal(learner.model_.restart_logliks_, by_ll.model_.restart_logliks_)
    assert by_ll.model_.restart_ == int(np.argmax(by_ll.model_.restart_logliks_))
    # Here the likelihood and the code length prefer different restarts (2 and 0).
    assert (by_ll.model_.restart_, learner.model_.restart_) == (2, 0)
    assert learner.documents_ != by_ll.documents_
    np.testing.assert_array_equal(learner.model_.params_.A, by_ll.model_.restart(0).params_.A)
    # One restart: nothing to choose, both criteria agree.
    one = {**kw, "n_init": 1}
    a = KeyMotionLearner(**one, restart_criterion="description_length").fit(sessions)
    b = KeyMotionLearner(**one).fit(sessions)
    assert a.keywords_ == b.keywords_ and a.occurrences_ == b.occurrences_
    with pytest.raises(InvalidInputError, match="needs extractor='mdl'"):
        KeyMotionLearner(n_states=6, n_iter=2, restart_criterion="description_length").fit(sessions)
    with pytest.raises(InvalidInputError, match="restart_criterion must be one of"):
        KeyMotionLearner(n_states=6, n_iter=2, restart_criterion="bic").fit(sessions)


# --------------------------------------------------------------------------- group_variants


def test_inside_is_a_contiguous_proper_part():
    import itertools

    from keymotion.documents import inside

    words = [w for n in range(5) for w in itertools.product(range(2), repeat=n)]
    for a in words:
        for b in words:
            parts = {b[i:j] for i in range(len(b)) for j in range(i + 1, len(b) + 1)} - {b}
            assert inside(a, b) == (len(a) > 0 and a in parts), (a, b)


@pytest.fixture(scope="module")
def grouped_mdl(fitted_mdl):
    data, plain = fitted_mdl
    learner = KeyMotionLearner(
        n_states=6, n_iter=10, random_state=0, extractor="mdl", group_variants=True
    )
    return data, plain, learner.fit(data.sessions)


def test_grouped_keywords_stand_for_all_their_spellings(grouped_mdl):
    from keymotion.variants import variant_groups

    data, plain, grouped = grouped_mdl
    ex = grouped.extraction_
    assert ex.keywords == plain.extraction_.keywords  # grouping changes nothing upstream
    counts = [len(ex.occurrence_spans(k)) for k in ex.keywords]
    assert grouped.variants_ == variant_groups(ex.keywords, counts)
    assert grouped.keywords_ == tuple(grouped.variants_)
    assert any(len(v) > 1 for v in grouped.variants_.values()), "the data must have variants"
    assert plain.variants_ == {k: (k,) for k in plain.keywords_}
    for rep, spellings in grouped.variants_.items():
        union = sorted(
            (o.session, o.start, o.stop) for k in spellings for o in plain.occurrences_[k]
        )
        assert [(o.session, o.start, o.stop) for o in grouped.occurrences_[rep]] == union
        assert {o.keyword for o in grouped.occurrences_[rep]} == {rep}
        np.testing.assert_array_equal(grouped.motion(rep).trajectory, plain.motion(rep).trajectory)
        for other in spellings[1:]:
            with pytest.raises(InvalidInputError, match="is a spelling of the keyword"):
                grouped.motion(other)
    # Recognition reports the group's keyword for every spelling.
    rep_of = {v: rep for rep, spellings in grouped.variants_.items() for v in spellings}
    for X in data.sessions[:4]:
        expected = [(o.start, o.stop, rep_of[o.keyword]) for o in plain.recognize(X)]
        assert [(o.start, o.stop, o.keyword) for o in grouped.recognize(X)] == expected


def test_trimmed_grouped_occurrences_are_the_spellings_merged(fitted_mdl):
    data, _ = fitted_mdl
    kw = dict(n_states=6, n_iter=10, random_state=0, extractor="mdl", trim=0.05)
    plain = KeyMotionLearner(**kw).fit(data.sessions)
    grouped = KeyMotionLearner(**kw, join_repeats=True, group_variants=True).fit(data.sessions)
    for rep, spellings in grouped.variants_.items():
        spans = sorted(
            (o.session, o.start, o.stop) for k in spellings for o in plain.occurrences_[k]
        )
        joined: list[list[int]] = []  # merge spans of one session that touch or overlap
        for d, a, b in spans:
            if joined and joined[-1][0] == d and a <= joined[-1][2]:
                joined[-1][2] = max(joined[-1][2], b)
            else:
                joined.append([d, a, b])
        assert [[o.session, o.start, o.stop] for o in grouped.occurrences_[rep]] == joined
    with pytest.raises(InvalidTypeError, match="group_variants must be True or False"):
        KeyMotionLearner(group_variants="yes").fit(data.sessions[:2])


def test_joined_motions_perform_what_the_person_does_in_one_go():
    from keymotion.motion import keyword_motion
    from keymotion.tutor import SimulatedTutor, held_out_vocabulary

    # Here a keyword is mostly performed twice without a rest (found by trying seeds,
    # before the noise floor: with it the circle reads whole here).
    tutor = SimulatedTutor(vocabulary=held_out_vocabulary())
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(0), n_per_topic=4)]
    # joined, never cut at rests; the parts by hand are the letters' (no alignment)
    kwargs = dict(
        random_state=0, n_init=1, split_rest=0, align=False, bouts=False, perform="rollout",
        noise_floor=None,
    )  # fmt: skip
    whole = KeyMotionLearner.from_method("keymotion-positions", **kwargs).fit(sessions)
    own = KeyMotionLearner.from_method("keymotion-positions", **kwargs, joined_motions=False)
    own.fit(sessions)
    parts = KeyMotionLearner.from_method("keymotion-positions", **kwargs, join_repeats=False)
    parts.fit(sessions)
    assert whole.keywords_ == own.keywords_ == parts.keywords_
    assert whole.occurrences_ == own.occurrences_
    changed = 0
    for kw in whole.keywords_:
        # By hand: each joined occurrence's parts (the unjoined occurrences inside it) and
        # its reading (the letters whose runs it overlaps).
        readings, n_parts = [], []
        for o in whole.occurrences_[kw]:
            doc = whole.documents_[o.session]
            ends = doc.starts + doc.durations
            inside = np.flatnonzero((doc.starts < o.stop) & (ends > o.start))
            readings.append((o.session, int(inside[0]), tuple(doc.letters[i] for i in inside)))
            n_parts.append(
                sum(
                    p.session == o.session and o.start <= p.start and p.stop <= o.stop
                    for p in parts.occurrences_[kw]
                )
            )
        k = sorted(n_parts)[(len(n_parts) - 1) // 2]
        motion, plain = whole.motion(kw), own.motion(kw)
        if k < 2:
            assert motion.letters == plain.letters == kw
            np.testing.assert_array_equal(motion.trajectory, plain.trajectory)
            continue
        changed += 1
        counts: dict[tuple[int, ...], int] = {}
        for (_, _, r), n in zip(readings, n_parts, strict=True):
            if n == k:
                counts[r] = counts.get(r, 0) + 1
        best = max(counts, key=lambda r: counts[r])  # first of the most frequent
        where = [(d, i) for d, i, r in readings if r == best]
        assert motion.letters == best and len(best) > len(kw)
        expected = keyword_motion(whole.model_.params_, best, whole.documents_, where, sessions)
        np.testing.assert_array_equal(motion.durations, expected.durations)
        np.testing.assert_allclose(motion.trajectory, expected.trajectory)
        assert motion.n_occurrences == len(where)
    assert changed, "the data must have a keyword performed twice in one go"
    # Recognition and the filter see the keywords, not the motions' letters.
    X = sessions[0]
    assert whole.recognize(X) == own.recognize(X)
    with pytest.raises(InvalidInputError, match="joined_motions=True needs join_repeats"):
        KeyMotionLearner(joined_motions=True, trim=0.05).fit(sessions[:2])
    with pytest.raises(InvalidTypeError, match="joined_motions must be True or False"):
        KeyMotionLearner(joined_motions="yes").fit(sessions[:2])


def test_adapt_prior_reads_each_groups_documents_with_its_version_of_the_states(tmp_path):
    from keymotion.io import load_model, save_learner

    sessions = make_motif_sessions(n_per_topic=2, random_state=4).sessions
    groups = ["ann" if i % 2 else "bob" for i in range(len(sessions))]
    learner = KeyMotionLearner(n_states=6, n_iter=10, adapt_prior=10.0, random_state=0)
    learner.fit(sessions, groups=groups)
    model = learner.model_
    assert model.session_groups_ == tuple(groups) and set(model.group_params_) == {"ann", "bob"}
    docs = model.documents(sessions, groups=groups)
    assert [d.letters for d in learner.documents_] == [d.letters for d in docs]
    shared = model.documents(sessions)
    assert [d.letters for d in learner.documents_] != [d.letters for d in shared]
    # new recordings are read with the shared states
    assert learner.document(sessions[0]).letters == shared[0].letters
    save_learner(learner, tmp_path / "m")
    saved = load_model(tmp_path / "m")
    assert saved.metadata["fit"]["session_groups"] == groups  # a record of the fit
    loaded = saved.learner
    assert loaded.adapt_prior == 10.0
    assert [d.letters for d in loaded.documents_] == [d.letters for d in learner.documents_]
    assert loaded.document(sessions[0]).letters == shared[0].letters  # recognises as fitted
    with pytest.raises(InvalidInputError, match="groups= gives every session's group"):
        KeyMotionLearner(n_states=6, n_iter=2).fit(sessions, groups=groups)
