"""Model folders round-trip exactly; forged or corrupted ones are refused; result records."""

from __future__ import annotations

import csv
import json
import warnings

import numpy as np
import pytest

from keymotion import KeyMotionLearner
from keymotion.datasets import make_motif_sessions
from keymotion.errors import InvalidInputError
from keymotion.io import (
    MODEL_VERSION,
    ModelFileError,
    SessionInfo,
    _sha256,
    documents_record,
    keywords_record,
    load_model,
    parse_letters,
    recognition_record,
    save_learner,
    write_frames_csv,
    write_trajectory_csv,
)
from keymotion.readers import read_recording

FAST = {"n_states": 6, "n_iter": 10, "random_state": 0}


@pytest.fixture(scope="module")
def fitted(motif):
    learner = KeyMotionLearner(**FAST).fit(motif)
    assert learner.keywords_, "the test data must give keywords"
    return learner


@pytest.fixture()
def folder(tmp_path, fitted, motif):
    names = [f"s{i}.csv" for i in range(len(motif))]
    sessions = [SessionInfo(n, len(X), 0, len(X)) for n, X in zip(names, motif, strict=True)]
    save_learner(
        fitted,
        tmp_path / "model",
        channels=("x", "y", "z"),
        rate=25.0,
        units="mm",
        sessions=sessions,
        data=motif,
        reader={"max_gap": 10},
    )
    return tmp_path / "model"


def test_round_trip_gives_identical_results(folder, fitted, motif):
    saved = load_model(folder)
    a, b = fitted, saved.learner
    assert saved.channels == ("x", "y", "z") and saved.rate == 25.0 and saved.units == "mm"
    assert saved.session_names == [f"s{i}.csv" for i in range(len(motif))]
    assert saved.reader == {"max_gap": 10}
    assert saved.metadata["fit"]["session_groups"] is None  # no adapt_prior
    for name in ("A", "Q", "Z", "pi"):
        np.testing.assert_array_equal(
            getattr(a.model_.params_, name), getattr(b.model_.params_, name)
        )
    np.testing.assert_array_equal(a.model_.loglik_history_, b.model_.loglik_history_)
    new = motif[4] + 0.5
    for X in (motif[0], new):
        np.testing.assert_array_equal(a.model_.posterior(X), b.model_.posterior(X))
        np.testing.assert_array_equal(a.model_.decode(X), b.model_.decode(X))
        np.testing.assert_array_equal(
            a.model_.decode(X, algorithm="viterbi"), b.model_.decode(X, algorithm="viterbi")
        )
        assert a.recognize(X) == b.recognize(X)
    assert a.keywords_ == b.keywords_
    assert a.documents_ == b.documents_
    assert a.extraction_.segmentations == b.extraction_.segmentations
    assert a.extraction_.totals == b.extraction_.totals
    assert dict(a.extraction_.wordlist.items()) == dict(b.extraction_.wordlist.items())
    assert a.occurrences_ == b.occurrences_
    for kw in a.keywords_:
        ma, mb = a.motion(kw), b.motion(kw)
        np.testing.assert_array_equal(ma.trajectory, mb.trajectory)
        np.testing.assert_array_equal(ma.durations, mb.durations)
        np.testing.assert_array_equal(ma.start, mb.start)
        assert ma.n_occurrences == mb.n_occurrences
    for X, Y in zip(saved.training_data(), motif, strict=True):
        np.testing.assert_array_equal(X, Y)


def test_learner_settings_round_trip(tmp_path, motif):
    learner = KeyMotionLearner(
        n_states=5,
        n_iter=3,
        decode="viterbi",
        min_duration=3,
        fit_transitions=True,
        ub=0.8,
        ma=1,
        max_n=6,
        random_state=7,
    ).fit(motif[:6])
    save_learner(learner, tmp_path / "m")
    back = load_model(tmp_path / "m").learner
    for name in ("n_states", "n_iter", "decode", "min_duration", "fit_transitions", "ub", "ma"):
        assert getattr(back, name) == getattr(learner, name), name
    assert back.max_n == 6 and back.random_state == 7
    # Decoding with the minimum duration is what documents of new motion use.
    assert back.document(motif[7]) == learner.document(motif[7])


def _rewrite_json(folder, change):
    path = folder / "model.json"
    meta = json.loads(path.read_text())
    change(meta)
    path.write_text(json.dumps(meta))


def test_other_format_version_is_refused(folder):
    _rewrite_json(folder, lambda m: m.update(version=MODEL_VERSION + 1))
    with pytest.raises(
        ModelFileError,
        match=rf"model format version {MODEL_VERSION + 1} .* reads version {MODEL_VERSION}",
    ):
        load_model(folder)


def test_not_a_model_and_bad_json(folder, tmp_path):
    _rewrite_json(folder, lambda m: m.update(format="something.else"))
    with pytest.raises(
        ModelFileError, match=r"is not a keymotion model \(format 'something.else'\)"
    ):
        load_model(folder)
    (folder / "model.json").write_text('{"format": "keymotion.model", ')
    with pytest.raises(ModelFileError, match=r"model\.json: is not valid JSON .* corrupted"):
        load_model(folder)
    with pytest.raises(ModelFileError, match="no such model folder"):
        load_model(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ModelFileError, match=r"no model\.json\); create one with keymotion learn"):
        load_model(tmp_path / "empty")


def test_tampered_npz_fails_the_checksum(folder):
    npz = folder / "model.npz"
    data = bytearray(npz.read_bytes())
    data[len(data) // 2] ^= 0xFF
    npz.write_bytes(bytes(data))
    with pytest.raises(ModelFileError, match=r"model\.npz: does not match the checksum"):
        load_model(folder)


def test_truncated_npz_with_matching_checksum_is_refused(folder):
    npz = folder / "model.npz"
    npz.write_bytes(npz.read_bytes()[:200])
    _rewrite_json(folder, lambda m: m.update(sha256=_sha256(npz)))
    with pytest.raises(ModelFileError, match=r"model\.npz: cannot be read as plain numeric arrays"):
        load_model(folder)


def test_pickled_object_arrays_are_never_loaded(folder, forge_model):
    forge_model(folder, lambda a: a.update(Z=np.array([object()], dtype=object)))
    with pytest.raises(ModelFileError, match=r"cannot be read as plain numeric arrays"):
        load_model(folder)


@pytest.mark.parametrize(
    ("arrays", "match"),
    [
        ({"A": np.zeros((2, 2), dtype=np.int64)}, r"array 'A' has dtype int64"),
        ({"Q": np.full((6, 3, 3), np.nan)}, r"array 'Q' holds NaN or inf"),
        ({"doc_letters": np.array([99], dtype=np.int64)}, r"document offsets do not fit"),
        ({"kw_start": np.zeros((1, 1, 1))}, r"key motion arrays do not fit"),
    ],
)
def test_forged_arrays_are_refused(folder, arrays, match, forge_model):
    forge_model(folder, lambda a: a.update(arrays))
    with pytest.raises(ModelFileError, match=match):
        load_model(folder)


def test_missing_array_is_refused(folder, forge_model):
    forge_model(folder, lambda a: a.pop("wl_df1"))
    with pytest.raises(ModelFileError, match=r"lacks the array\(s\) wl_df1"):
        load_model(folder)


def test_edited_settings_that_do_not_fit_the_arrays(folder):
    _rewrite_json(folder, lambda m: m["learner"].update(n_states=4))
    with pytest.raises(ModelFileError, match="do not fit the arrays"):
        load_model(folder)
    _rewrite_json(folder, lambda m: m["learner"].update(n_states=6, bogus=1))
    with pytest.raises(ModelFileError, match="inconsistent or forged"):
        load_model(folder)


def test_edited_channels_and_rate(folder):
    _rewrite_json(folder, lambda m: m.update(channels=["x"]))
    with pytest.raises(ModelFileError, match="1 channel names for 3 channels"):
        load_model(folder)
    _rewrite_json(folder, lambda m: m.update(channels=["x", "y", "z"], rate=-3))
    with pytest.raises(ModelFileError, match="invalid rate -3"):
        load_model(folder)


def test_missing_npz_and_tampered_training_data(folder):
    train = folder / "training.npz"
    train.write_bytes(train.read_bytes()[:-10])
    with pytest.raises(ModelFileError, match=r"training\.npz: does not match the checksum"):
        load_model(folder).training_data()
    (folder / "model.npz").unlink()
    with pytest.raises(ModelFileError, match=r"model\.npz: is missing"):
        load_model(folder)


def test_no_pickle_anywhere_in_the_saved_files(folder):
    for name in ("model.npz", "training.npz"):
        with np.load(folder / name, allow_pickle=False) as z:
            assert all(z[k].dtype != object for k in z.files)


# --------------------------------------------------------------------------- records


def test_keywords_and_documents_records(fitted, motif):
    names = [f"s{i}" for i in range(len(motif))]
    rec = keywords_record(fitted, names, frame_offsets=[2] * len(motif))
    assert rec["format"] == "keymotion.keywords" and rec["n_documents"] == len(motif)
    assert [tuple(r["letters"]) for r in rec["keywords"]] == list(fitted.keywords_)
    for row, kw in zip(rec["keywords"], fitted.keywords_, strict=True):
        entry = fitted.extraction_.wordlist[kw]
        assert (row["df1"], row["df2"], row["score"]) == (entry.df1, entry.df2, entry.score)
        assert row["occurrences"] == [
            {"session": names[o.session], "start": o.start + 2, "stop": o.stop + 2}
            for o in fitted.occurrences_[kw]
        ]
    docs = documents_record(fitted, names)
    for entry, doc in zip(docs["sessions"], fitted.documents_, strict=True):
        assert entry["letters"] == list(doc.letters)
        assert entry["starts"] == doc.starts.tolist()
        assert sum(len(s) for s in entry["segments"]) == len(doc)


def test_frames_csv_has_every_row_of_every_file(tmp_path, fitted, motif):
    names = [f"s{i}" for i in range(len(motif))]
    n_rows = [len(X) + 3 for X in motif]  # say three rows were dropped at each start
    path = write_frames_csv(tmp_path / "f.csv", fitted.documents_, names, n_rows, [3] * len(motif))
    with path.open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == sum(n_rows)
    first = [int(r["state"]) for r in rows if r["session"] == "s0"]
    assert first[:4] == [-1, -1, -1, -1]  # dropped rows and the first (unmodelled) frame
    np.testing.assert_array_equal(first[4:], fitted.model_.decode(motif[0])[1:])


def test_trajectory_csv_reads_back_as_a_recording(tmp_path, fitted):
    kw = fitted.keywords_[0]
    traj = fitted.motion(kw).trajectory
    path = write_trajectory_csv(tmp_path / "t.csv", traj, ("x", "y", "z"), rate=25.0)
    rec = read_recording(path)
    np.testing.assert_array_equal(rec.X, traj)
    assert rec.channels == ("x", "y", "z") and rec.rate == pytest.approx(25.0)


def test_recognition_record_adds_offsets_and_seconds(fitted, motif):
    found = {"a.csv": fitted.recognize(motif[0])}
    rec = recognition_record(found, {"a.csv": 5}, rate=25.0)
    occ = rec["sessions"][0]["occurrences"]
    assert [(o["start"], o["stop"]) for o in occ] == [
        (o.start + 5, o.stop + 5) for o in found["a.csv"]
    ]
    assert all(o["start_s"] == o["start"] / 25.0 for o in occ)


@pytest.mark.parametrize("text", ["7,9,4,3", "[7, 9, 4, 3]", "7 9 4 3", " (7,9, 4,3) "])
def test_parse_letters(text):
    assert parse_letters(text) == (7, 9, 4, 3)


def test_parse_letters_errors():
    with pytest.raises(ValueError, match="write it like 7,9,4,3"):
        parse_letters("a,b")
    with pytest.raises(ValueError, match="negative letter"):
        parse_letters("1,-2")


@pytest.mark.parametrize(
    "chunker",
    [
        {"criterion": "gain"},
        {"criterion": "gain", "phrases": True},
        {"criterion": "gain", "shift": True},
    ],
)
def test_mdl_learner_round_trips(tmp_path, motif, chunker):
    a = KeyMotionLearner(**FAST, extractor="mdl", chunker=chunker).fit(motif)
    assert a.keywords_, "the test data must give MDL keywords"
    save_learner(a, tmp_path / "m", data=motif)
    b = load_model(tmp_path / "m").learner
    assert (b.extractor, b.chunker) == ("mdl", chunker)
    assert b.extraction_.config == a.extraction_.config
    assert a.keywords_ == b.keywords_ and a.occurrences_ == b.occurrences_
    assert a.extraction_.segmentations == b.extraction_.segmentations
    assert dict(a.extraction_.wordlist.items()) == dict(b.extraction_.wordlist.items())
    for X in (motif[0], motif[4] + 0.5):
        assert a.recognize(X) == b.recognize(X)
    for kw in a.keywords_:
        np.testing.assert_array_equal(a.motion(kw).trajectory, b.motion(kw).trajectory)


def test_restart_choice_round_trips(tmp_path, motif):
    a = KeyMotionLearner(
        **{**FAST, "random_state": 2}, n_init=3, extractor="mdl",
        restart_criterion="description_length",
    ).fit(motif)  # fmt: skip
    save_learner(a, tmp_path / "m", data=motif)
    b = load_model(tmp_path / "m").learner
    assert b.restart_criterion == "description_length"
    assert b.model_.restart_ == a.model_.restart_
    # A loaded model has only the kept restart, under its own number.
    k = b.model_.restart_
    np.testing.assert_array_equal(b.model_.restart(k).params_.A, a.model_.params_.A)
    with pytest.raises(InvalidInputError, match=f"restart must be an integer in {k} .. {k}"):
        b.model_.restart((k + 1) % 3)
    np.testing.assert_array_equal(b.restart_description_lengths_, a.restart_description_lengths_)
    assert a.keywords_ == b.keywords_ and a.occurrences_ == b.occurrences_
    # A file from before this setting: the likelihood's choice, no code lengths.
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    del meta["learner"]["restart_criterion"]
    del meta["fit"]["restart"], meta["fit"]["restart_description_lengths"]
    (tmp_path / "m" / "model.json").write_text(json.dumps(meta))
    old = load_model(tmp_path / "m").learner
    assert old.restart_criterion == "likelihood" and old.restart_description_lengths_ is None
    assert old.model_.restart_ == int(np.argmax(a.model_.restart_logliks_))
    meta["fit"]["restart"] = 7
    (tmp_path / "m" / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ModelFileError, match="fit.restart = 7"):
        load_model(tmp_path / "m")


@pytest.mark.parametrize(
    "settings",
    [  # both find keywords one edit apart on their data (asserted below)
        dict(n_states=6, n_iter=10, random_state=0, extractor="mdl", trim=0.05, join_repeats=True),
        dict(n_states=10, n_iter=5, random_state=0),  # Umemura's extractor
    ],
)
def test_grouped_variants_round_trip(tmp_path, settings):
    data = make_motif_sessions(random_state=0 if "extractor" in settings else 1).sessions
    a = KeyMotionLearner(**settings, group_variants=True).fit(data)
    assert any(len(v) > 1 for v in a.variants_.values()), "the data must have variants"
    save_learner(a, tmp_path / "m", data=data)
    b = load_model(tmp_path / "m").learner
    assert b.group_variants and b.variants_ == a.variants_ and b.keywords_ == a.keywords_
    assert b.extraction_.keywords == a.extraction_.keywords
    assert b.occurrences_ == a.occurrences_
    assert a.recognize(data[0]) == b.recognize(data[0])
    record = keywords_record(a)
    assert [r["variants"] for r in record["keywords"]] == [
        [list(v) for v in a.variants_[k][1:]] for k in a.keywords_
    ]
    # Keywords stored grouped under settings that say they are not: refused.
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    meta["learner"]["group_variants"] = False
    (tmp_path / "m" / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ModelFileError, match="not the extracted keywords"):
        load_model(tmp_path / "m")


def test_mdl_model_whose_documents_were_edited_is_refused(tmp_path, motif, forge_model):
    a = KeyMotionLearner(**FAST, extractor="mdl").fit(motif)
    save_learner(a, tmp_path / "m")

    def relabel(arrays):  # still valid documents: the stored keywords no longer follow
        arrays["doc_letters"] = (arrays["doc_letters"] + 1) % FAST["n_states"]

    forge_model(tmp_path / "m", relabel)
    with pytest.raises(ModelFileError, match="does not reproduce the stored keywords"):
        load_model(tmp_path / "m")


def test_joined_motions_round_trip(tmp_path, forge_model):
    from keymotion.tutor import SimulatedTutor, held_out_vocabulary

    tutor = SimulatedTutor(vocabulary=held_out_vocabulary())
    data = [r.X for r in tutor.record_sessions(np.random.default_rng(0), n_per_topic=4)]
    # as found, before the noise floor (the default since 2026-12-25 reads the circle whole)
    a = KeyMotionLearner.from_method(
        "keymotion-positions", random_state=0, n_init=1, noise_floor=None
    ).fit(data)
    changed = [k for k, m in a.motions_.items() if m.letters != k]
    assert changed, "the data must have a keyword performed twice in one go"
    save_learner(a, tmp_path / "m", data=data)
    b = load_model(tmp_path / "m").learner
    assert b.joined_motions and b.keywords_ == a.keywords_
    for k in a.keywords_:
        assert b.motions_[k].letters == a.motions_[k].letters
        np.testing.assert_array_equal(b.motions_[k].durations, a.motions_[k].durations)
        np.testing.assert_array_equal(b.motions_[k].trajectory, a.motions_[k].trajectory)
    rows = {tuple(r["letters"]): r for r in keywords_record(a)["keywords"]}
    for k in a.keywords_:
        assert rows[k]["performed"] == list(a.motions_[k].letters)
        assert len(rows[k]["durations"]) == len(rows[k]["performed"])
    # Motions that are not their keywords under settings that say they must be: refused.
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    meta["learner"]["joined_motions"] = False
    (tmp_path / "m" / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ModelFileError, match="joined_motions is off"):
        load_model(tmp_path / "m")
    meta["learner"]["joined_motions"] = True
    (tmp_path / "m" / "model.json").write_text(json.dumps(meta))

    def bad_letter(arrays):
        arrays["mo_letters"][0] = 99

    forge_model(tmp_path / "m", bad_letter)
    with pytest.raises(ModelFileError, match="not a model state"):
        load_model(tmp_path / "m")


def test_files_before_joined_motions_perform_their_keywords(tmp_path, motif, forge_model):
    a = KeyMotionLearner(**FAST).fit(motif)
    save_learner(a, tmp_path / "m")

    def old(arrays):  # written before key motions could spell other letters
        del arrays["mo_letters"], arrays["mo_offsets"]

    forge_model(tmp_path / "m", old)
    b = load_model(tmp_path / "m").learner
    assert not b.joined_motions
    for k in a.keywords_:
        assert b.motions_[k].letters == k
        np.testing.assert_array_equal(b.motions_[k].trajectory, a.motions_[k].trajectory)


def test_method_constants_are_recorded_and_a_change_warns(folder, monkeypatch):
    from keymotion import movement, pipeline
    from keymotion.io import ModelConstantsWarning

    meta = json.loads((folder / "model.json").read_text())
    now = {
        "still_hysteresis": 2.0,
        "centred_exemplar": True,
        "rest_floor_at_window": True,
        "bout_noise_factor": 3.0,
        "merge_same_movements": True,
        "chained_variants": False,
        "bout_rest_chosen": True,
        "rest_within_se": False,
        "rest_letters_alike": False,
        "spread_over_all": True,
        "trim_rest_at_floor": True,
        "rest_from_stills": True,
        "cut_within_gap": True,
        "moving_keywords": True,
    }
    assert meta["fit"]["constants"] == pipeline.method_constants() == now
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the same constants: silent
        load_model(folder)
    monkeypatch.setattr(movement, "STILL_HYSTERESIS", 1.0)  # learned before the hysteresis
    with pytest.warns(ModelConstantsWarning, match=r"still_hysteresis=2\.0 \(now 1\.0\)"):
        back = load_model(folder).learner
    assert back.keywords_  # loaded as learned
    monkeypatch.undo()
    subset = {"still_hysteresis": 2.0}  # written before the other constants: loads
    (folder / "model.json").write_text(
        json.dumps({**meta, "fit": {**meta["fit"], "constants": subset}})
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_model(folder)
    bads = ({"still_hysteresis": 2.0, "unknown": 1}, {**now, "centred_exemplar": 1}, [])
    for bad in bads:
        edited = {**meta, "fit": {**meta["fit"], "constants": bad}}
        (folder / "model.json").write_text(json.dumps(edited))
        with pytest.raises(ModelFileError, match="fit.constants"):
            load_model(folder)
    older = {**meta, "fit": {k: v for k, v in meta["fit"].items() if k != "constants"}}
    (folder / "model.json").write_text(json.dumps(older))  # written before they were recorded
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_model(folder)


def test_rest_relative_learner_round_trips_and_reads_new_recordings_the_same(tmp_path):
    """rest_anchor is saved; the loaded SARM takes the rest posture away as the fitted one."""
    from keymotion.movement import rest_posture
    from keymotion.pipeline import method_settings
    from keymotion.tutor import SimulatedTutor

    recs = SimulatedTutor().record_sessions(np.random.default_rng(0), n_per_topic=3)
    data = [r.X for r in recs]
    a = KeyMotionLearner(
        **method_settings("keymotion-positions", n_init=1, n_iter=10), rest_anchor=25,
        random_state=0,
    ).fit(data)  # fmt: skip
    assert a.model_.rest_anchor == 25
    save_learner(a, tmp_path / "m", data=data)
    meta = json.loads((tmp_path / "m" / "model.json").read_text())
    assert meta["learner"]["rest_anchor"] == 25
    b = load_model(tmp_path / "m").learner
    assert b.rest_anchor == 25 and b.model_.rest_anchor == 25
    new = data[2] + np.array([40.0, -30.0, 20.0])  # the same motion, another place
    np.testing.assert_array_equal(a.model_.decode(new), b.model_.decode(new))
    assert a.recognize(new) == b.recognize(new)
    # relative to the rest posture, the place does not matter to the states
    np.testing.assert_allclose(a.model_.posterior(new), a.model_.posterior(data[2]), atol=1e-6)
    assert np.allclose(rest_posture(new, 25) - rest_posture(data[2], 25), [40.0, -30.0, 20.0])


def test_read_person_reads_a_vocabulary_file_and_the_given_settings_win(tmp_path):
    from keymotion.io import read_person, read_table

    path = tmp_path / "p.toml"
    path.write_text(
        'response = "nod"\n[person]\nnoise_mm = 3.0\nrest_s = [1.0, 4.0]\n'
        '[[gestures]]\nname = "nod"\nvia_points = [[0, 0, -60], [0, 0, 0]]\ndurations = 0.3\n'
        "meaningful = true\n"
    )
    tutor = read_person(path)
    assert (tutor.response, tutor.noise_mm, tutor.rest_s) == ("nod", 3.0, (1.0, 4.0))
    louder = read_person(path, noise_mm=5.0)
    assert (louder.noise_mm, louder.rest_s) == (5.0, (1.0, 4.0))
    (tmp_path / "p.json").write_text('{"gestures": [], "person": 3}')
    with pytest.raises(InvalidInputError, match="'gestures' must be a non-empty list"):
        read_person(tmp_path / "p.json", noise_mm=5.0)
    with pytest.raises(InvalidInputError, match="no such vocabulary file"):
        read_person(tmp_path / "none.toml")
    (tmp_path / "p.txt").write_text("name = nod")
    with pytest.raises(InvalidInputError, match="vocabulary files must end in .toml or .json"):
        read_table(tmp_path / "p.txt", "vocabulary file", (".toml", ".json"))
