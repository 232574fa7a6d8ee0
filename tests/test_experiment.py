"""The paper's experiment end to end with the simulated person and robot."""

from __future__ import annotations

import json

import numpy as np
import pytest

from keymotion.cli import main
from keymotion.errors import InvalidInputError
from keymotion.experiment import run_experiment, true_spans
from keymotion.interaction import SmoothingRobot
from keymotion.tutor import SimulatedTutor


@pytest.fixture(scope="module")
def paper_run():
    return run_experiment(seed=0)


def test_the_experiment_is_consistent(paper_run):
    res = paper_run
    assert len(res.recordings) == 21
    assert [r.topic for r in res.recordings[:8]] == ["up-down"] * 7 + ["square"]
    inter = res.interaction
    assert set(inter.kept) | set(inter.dropped) == set(res.learner.keywords_)
    assert len(inter.demonstrations) == 5 * len(res.learner.keywords_)
    # The scoring truth is the tutor's own judgement of each executed keyword motion.
    tutor, robot = SimulatedTutor(), SmoothingRobot()
    for kw, name in res.judged.items():
        assert name == tutor.judge(robot.execute(res.learner.motion(kw).trajectory))
    spans = true_spans(res.recordings, tutor)
    n_planted = {g: sum(r.count(g) for r in res.recordings) for g in ("up-down", "square")}
    assert {g: len(v) for g, v in spans.items()} == n_planted
    assert n_planted["up-down"] >= 28 and n_planted["square"] >= 21
    assert 0.0 <= res.motif.f1 <= 1.0


def test_same_seed_same_experiment(paper_run):
    again = run_experiment(seed=0)
    assert again.learner.keywords_ == paper_run.learner.keywords_
    assert again.interaction.kept == paper_run.interaction.kept
    np.testing.assert_array_equal(again.recordings[3].X, paper_run.recordings[3].X)


@pytest.mark.xfail(
    strict=True,
    reason="The paper's pipeline (SPEC defaults) does not find and keep both motions on "
    "the realistic simulated person (docs/demo.md); discovery is improved in issue 6.",
)
def test_up_down_and_square_are_found_and_kept(paper_run):
    assert set(paper_run.motions_kept) == {"up-down", "square"}
    assert paper_run.kept_exactly_meaningful


def test_keymotion_method_finds_the_motions_far_better_than_the_paper():
    """The benchmark (docs/demo.md, 20 seeds) in small: same recordings, both methods.

    Over four seeds, because one seed can fail either way (per-seed sd of F1 about 0.2).
    """
    from keymotion.pipeline import method_settings
    from keymotion.reactions import ContingencyRule

    paper_f1, ours_f1, up_down_found, meaningful_kept, meaningless_kept = [], [], 0, 0, 0
    for seed in (1, 2, 3, 4):
        paper = run_experiment(seed=seed, n_demos=2)
        ours = run_experiment(
            seed=seed, n_demos=2, rule=ContingencyRule(), n_baseline=5,
            **method_settings("keymotion-positions"),
        )  # fmt: skip
        paper_f1.append(paper.motif.f1)
        ours_f1.append(ours.motif.f1)
        up_down_found += ours.motif.per_class["up-down"][3] >= 0.5
        kept = set(ours.interaction.kept)
        meaningful_kept += len(kept & set(ours.meaningful))
        meaningless_kept += len(kept - set(ours.meaningful))
    assert np.mean(ours_f1) >= np.mean(paper_f1) + 0.4
    assert up_down_found >= 3
    # The contingency filter keeps mostly keywords that the person answers.
    assert meaningless_kept < meaningful_kept


def test_keymotion_method_seeded_run_finds_and_keeps_both_motions():
    """A seeded end-to-end regression guard (issue 3): seed 5 is one where it works.

    The tutor's data are hand positions, so this is keymotion's method for
    positions, as ``keymotion demo`` runs it. Both motions are kept in only some
    seeds (12 of 20 in docs/demo_paper.md; seeds 0-4 keep the up-down alone or
    miss the square), so this is not a claim about every seed; it fails if the
    method regresses here.
    """
    from keymotion.pipeline import method_settings
    from keymotion.reactions import ContingencyRule

    res = run_experiment(
        seed=5, rule=ContingencyRule(), n_baseline=10, **method_settings("keymotion-positions")
    )
    assert set(res.motions_kept) == {"up-down", "square"}
    assert res.kept_exactly_meaningful
    assert res.motif.f1 >= 0.8


def test_demo_command_writes_the_result_files(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--seed", "1", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "role reversal" in out and "motif-set F1" in out
    kw = json.loads((tmp_path / "keywords.json").read_text())
    inter = json.loads((tmp_path / "interaction.json").read_text())
    assert kw["format"] == "keymotion.keywords" and kw["version"] == 1
    assert kw["n_documents"] == 21
    for row in kw["keywords"]:
        assert {"letters", "df1", "df2", "score", "occurrences", "kept"} <= set(row)
        for occ in row["occurrences"]:
            assert occ["session"].startswith("session-") and 0 < occ["start"] < occ["stop"]
    letters = [r["letters"] for r in kw["keywords"]]
    assert sorted(inter["kept"] + inter["dropped"]) == sorted(letters)
    assert {e["n_trials"] for e in inter["evidence"]} <= {5}
    # keymotion's filter confirms what it keeps in a second round of 5 demonstrations.
    assert "5 demonstrations each, 5 more for each kept one" in " ".join(out.split())
    assert set(map(tuple, inter["kept"])) <= set(map(tuple, inter["screened"]))
    confirmed = inter["confirmation"]["evidence"]
    assert [e["action"] for e in confirmed] == inter["screened"]
    assert {e["n_trials"] for e in confirmed} == {5}
    assert len(inter["baseline"]) == len(inter["confirmation"]["baseline"]) == 20  # the default
    for action, response in inter["responses"].items():
        assert [int(a) for a in action.split(",")] in inter["kept"]
        assert response in letters
    # keymotion's robot practises every key motion first; the commands it sent are saved.
    assert "each practised first (2 updates, gain 1.5)" in " ".join(out.split())
    assert "noise floor under the states: " in out  # keymotion-positions' 'auto'
    assert "measured from what the trim calls still" in " ".join(out.split())
    assert inter["practice"]["updates"] == 2
    commands = inter["practice"]["commands"]
    assert sorted(commands) == sorted(",".join(map(str, k)) for k in letters)
    assert all(np.asarray(u).ndim == 2 and np.asarray(u).shape[1] == 3 for u in commands.values())
    assert inter["practice"]["gain"] == 1.5  # keymotion's robot learns with gain 1.5
    # and performs each key motion's occurrences averaged (keymotion-positions' default)
    from keymotion.io import load_model

    assert load_model(tmp_path).learner.average_exemplar is True


def test_demo_average_exemplar_needs_an_exemplar_and_can_be_turned_off(tmp_path, capsys):
    argv = ["demo", "--out", str(tmp_path), "--quiet", "--no-report", "--method", "paper"]
    assert main([*argv, "--average-exemplar"]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "--average-exemplar averages the occurrences" in err and "--method paper" in err
    from keymotion.io import load_model

    medoid = ["demo", "--out", str(tmp_path / "m"), "--quiet", "--no-report"]
    assert main([*medoid, "--no-average-exemplar"]) == 0  # the method before: the medoid
    assert load_model(tmp_path / "m").learner.average_exemplar is False


def test_demo_runs_every_named_vocabulary_and_names_the_choices_when_wrong(tmp_path, capsys):
    from keymotion.tutor import VOCABULARIES, fifth_vocabulary

    assert set(VOCABULARIES) == {
        "paper",
        "alternative",
        "held-out",
        "fourth",
        "fifth",
        "sixth",
        "seventh",
    }
    out = tmp_path / "fifth"
    argv = ["demo", "--out", str(out), "--vocabulary", "fifth", "--quiet", "--no-report"]
    assert main(argv) == 0
    inter = json.loads((out / "interaction.json").read_text())
    assert inter["kept"] or inter["dropped"]
    assert fifth_vocabulary().meaningful_names == ("chop", "stir")
    capsys.readouterr()
    assert main(["demo", "--out", str(tmp_path / "x"), "--vocabulary", "eights"]) == 2
    err = capsys.readouterr().err
    names = "'alternative', 'fifth', 'fourth', 'held-out', 'paper', 'seventh', 'sixth'"
    assert names in err and "'eights'" in err


def test_demo_practice_is_the_robots_rehearsals(tmp_path, capsys):
    argv = ["demo", "--quiet", "--no-report", "--method", "paper"]
    assert main([*argv, "--out", str(tmp_path / "paper")]) == 0
    assert "practice" not in json.loads((tmp_path / "paper" / "interaction.json").read_text())
    assert "practised" not in capsys.readouterr().out
    assert main([*argv, "--out", str(tmp_path / "p1"), "--practice", "1"]) == 0
    inter = json.loads((tmp_path / "p1" / "interaction.json").read_text())
    assert inter["practice"]["updates"] == 1 and inter["practice"]["gain"] == 1.0
    capsys.readouterr()
    assert (
        main([*argv, "--out", str(tmp_path / "g"), "--practice", "1", "--practice-gain", "1.5"])
        == 0
    )
    inter = json.loads((tmp_path / "g" / "interaction.json").read_text())
    assert inter["practice"]["gain"] == 1.5
    capsys.readouterr()
    assert main(["demo", "--out", str(tmp_path / "x"), "--practice", "-1"]) == 2
    assert "--practice must be 0 or more (0: no rehearsal), got -1" in capsys.readouterr().err
    assert main(["demo", "--out", str(tmp_path / "x"), "--practice-gain", "2"]) == 2
    assert "--practice-gain must lie in (0, 2) (1: the textbook update), got 2.0" in (
        capsys.readouterr().err
    )


def test_demo_idle_sets_the_filters_baseline_windows_per_round(tmp_path, capsys):
    out = tmp_path / "idle"
    argv = ["demo", "--out", str(out), "--idle", "3", "--quiet", "--no-report"]
    assert main(argv) == 0
    inter = json.loads((out / "interaction.json").read_text())
    assert len(inter["baseline"]) == 3
    assert inter["screened"], "seed 0 keeps some keywords, so a confirmation round ran"
    assert len(inter["confirmation"]["baseline"]) == 3  # with its own windows, as many
    capsys.readouterr()
    for bad in (["--idle", "0"], ["--idle", "5", "--method", "paper"]):
        assert main(["demo", "--out", str(tmp_path / "x"), *bad]) == 2
        err = capsys.readouterr().err
        assert f"--idle {bad[1]}" in err and "--method keymotion" in err


# ------------------------------------------------------- a simulated person of one's own

SIXTH_TOML = """
# the sixth vocabulary, written out by hand
[[gestures]]
name = "ell"
via_points = [[0, 0, 150], [150, 0, 150], [0, 0, 0]]
durations = [0.5, 0.5, 0.7]
meaningful = true

[[gestures]]
name = "rock"
via_points = [[40, 0, 0], [-40, 0, 0], [40, 0, 0], [-40, 0, 0], [40, 0, 0], [-40, 0, 0],
              [0, 0, 0]]
durations = 0.2
meaningful = true

[[gestures]]
name = "reach-up"
via_points = [[0, 0, 150], [0, 0, 0]]
durations = 0.5

[[gestures]]
name = "drift"
via_points = [[-50, 0, 0], [0, 0, 0]]
durations = 1.0

[[gestures]]
name = "flick"
via_points = [[0, 40, 30], [0, 0, 0]]
durations = 0.15
"""


def test_a_vocabulary_file_runs_the_demo_as_the_built_in_vocabulary(tmp_path, capsys):
    """--vocabulary FILE: the sixth vocabulary written out gives the built-in one's results."""
    (tmp_path / "sixth.toml").write_text(SIXTH_TOML)
    argv = ["demo", "--quiet", "--no-report", "--vocabulary"]
    assert main([*argv, "sixth", "--out", str(tmp_path / "named")]) == 0
    assert main([*argv, str(tmp_path / "sixth.toml"), "--out", str(tmp_path / "file")]) == 0
    named, filed = (
        json.loads((tmp_path / d / "interaction.json").read_text()) for d in ("named", "file")
    )
    assert (tmp_path / "named" / "keywords.json").read_text() == (
        tmp_path / "file" / "keywords.json"
    ).read_text()
    # the person is recorded: where it came from, its gestures and its response
    assert named.pop("person")["vocabulary"] == "sixth"
    person = filed.pop("person")
    assert person["vocabulary"] == str(tmp_path / "sixth.toml")
    assert [g["name"] for g in person["gestures"]] == ["ell", "rock", "reach-up", "drift", "flick"]
    assert person["response"] == "ell" and "person" not in person  # default settings
    assert named == filed


def test_a_person_from_plain_data_moves_as_the_settings_say():
    from keymotion.tutor import person_from_mapping, person_mapping, sixth_vocabulary

    tutor = SimulatedTutor(vocabulary=sixth_vocabulary(), noise_mm=3.0, rest_s=(1.0, 4.0))
    record = person_mapping(tutor)
    assert record["person"] == {"noise_mm": 3.0, "rest_s": [1.0, 4.0]}
    again = person_from_mapping(json.loads(json.dumps(record)))  # as read back from a file
    assert again.noise_mm == 3.0 and again.rest_s == (1.0, 4.0) and again.response == "ell"
    for a, b in zip(
        tutor.record_sessions(np.random.default_rng(4), n_per_topic=1),
        again.record_sessions(np.random.default_rng(4), n_per_topic=1),
        strict=True,
    ):
        assert np.array_equal(a.X, b.X) and a.spans == b.spans
    quieter = person_from_mapping({**record, "person": {"noise_mm": 0.5}})
    assert quieter.noise_mm == 0.5 and quieter.rest_s == SimulatedTutor().rest_s
    assert person_from_mapping({**record, "response": "rock"}).response == "rock"


GESTURE = '{"name": "nod", "via_points": [[0, 0, -40], [0, 0, 0]], "durations": 0.3%s}'


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            '{"gestures": [%s], "persons": {}}' % (GESTURE % ', "meaningful": true'),
            "unknown key 'persons'",
        ),  # fmt: skip
        ('{"gestures": []}', "'gestures' must be a non-empty list"),
        ('{"gestures": [{"name": "nod", "via_points": [[0, 0, 1]]}]}', "gesture 1: no 'durations'"),
        ('{"gestures": [%s]}' % (GESTURE % ', "speed": 2'), "gesture 1: unknown key 'speed'"),
        ('{"gestures": [%s]}' % (GESTURE % ""), "no meaningful gesture"),
        (
            '{"gestures": [%s], "person": {"noise": 3}}' % (GESTURE % ', "meaningful": true'),
            "unknown person setting 'noise'",
        ),  # fmt: skip
        (
            '{"gestures": [%s], "person": {"noise_mm": -1}}' % (GESTURE % ', "meaningful": true'),
            "person.json: noise_mm must be a finite number >= 0",
        ),  # fmt: skip
        (
            '{"gestures": [%s], "response": "wave"}' % (GESTURE % ', "meaningful": true'),
            "response 'wave' is none of the gestures ['nod']",
        ),  # fmt: skip
        ('{"gestures": [%s]' % (GESTURE % ""), "is not valid JSON"),
    ],
)
def test_a_bad_vocabulary_file_is_one_clear_line(tmp_path, capsys, text, expected):
    path = tmp_path / "person.json"
    path.write_text(text)
    argv = ["demo", "--quiet", "--no-report", "--out", str(tmp_path / "out")]
    assert main([*argv, "--vocabulary", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"keymotion: error: {path}") and expected in err, err
    assert err.count("\n") == 1 and not (tmp_path / "out").exists()


def test_a_vocabulary_that_is_neither_a_name_nor_a_file_of_gestures(tmp_path, capsys):
    argv = ["demo", "--quiet", "--no-report", "--out", str(tmp_path / "out"), "--vocabulary"]
    assert main([*argv, str(tmp_path / "gone.toml")]) == 2
    assert "gone.toml: no such vocabulary file" in capsys.readouterr().err
    (tmp_path / "person.txt").write_text("name = nod")
    assert main([*argv, str(tmp_path / "person.txt")]) == 2
    assert "or a file of gestures ending in .toml, .json, .yaml, .yml" in capsys.readouterr().err


def test_self_recognition_finds_a_gesture_too_small_for_the_persons_judge(tmp_path, capsys):
    """A 30 mm tap against 5 mm of via-point jitter: the person does not know their own tap."""
    from keymotion.tutor import person_from_mapping

    tap = {"name": "tap", "via_points": [[0, 0, -30], [0, 0, 0]] * 3, "durations": 0.15}
    circle = {
        "name": "circle",
        "via_points": [[100, 0, 100], [0, 0, 200], [-100, 0, 100], [0, 0, 0]],
        "durations": 0.3,
        "meaningful": True,
    }
    person = {"gestures": [{**tap, "meaningful": True}, circle]}
    shares = person_from_mapping(person).self_recognition(np.random.default_rng(0), 20)
    assert list(shares) == ["tap", "circle"]
    assert shares["tap"] < 0.5 and shares["circle"] >= 0.95
    assert min(SimulatedTutor().self_recognition(np.random.default_rng(0), 20).values()) >= 0.95
    with pytest.raises(InvalidInputError, match="n must be an integer >= 1"):
        SimulatedTutor().self_recognition(np.random.default_rng(0), 0)

    path = tmp_path / "tap.json"
    path.write_text(json.dumps(person))
    argv = ["demo", "--quiet", "--no-report", "--vocabulary", str(path), "--states", "6"]
    assert main([*argv, "--out", str(tmp_path / "out")]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "own 'tap' performances a 'tap'" in out and "'circle'" not in out.split("warning")[1]
    assert "person.via_jitter_mm, now 5 mm" in out  # the person's own settings, not a default
    recorded = json.loads((tmp_path / "out" / "interaction.json").read_text())["person"]
    assert recorded["self_recognition"]["circle"] >= 0.9 > recorded["self_recognition"]["tap"]


def test_demo_rest_anchor_reads_the_states_relative_to_the_rest(tmp_path, capsys):
    argv = ["demo", "--quiet", "--no-report", "--states", "6", "--rest-anchor", "1"]
    assert main([*argv, "--out", str(tmp_path / "r")]) == 0
    assert "anchored at rests of 25 frames (1.00 s)" in " ".join(capsys.readouterr().out.split())
    meta = json.loads((tmp_path / "r" / "model.json").read_text())
    assert meta["learner"]["rest_anchor"] == 25
    # the paper's robot performs the states' rollout, which would be relative to the rest
    assert main([*argv, "--method", "paper", "--out", str(tmp_path / "p")]) == 2
    assert "needs perform='exemplar'" in capsys.readouterr().err
