"""The ``learn``, ``recognize``, ``generate``, ``report`` and ``formats`` commands, via main(argv).

Every format is learned from through the entry point and the outputs are
compared with :class:`keymotion.KeyMotionLearner` fitted on the same arrays
with the same settings and seed.
"""

from __future__ import annotations

import csv
import json
import re

import numpy as np
import pytest

import keymotion.cli as cli
from keymotion import KeyMotionLearner
from keymotion.cli import main
from keymotion.datasets import make_motif_sessions
from keymotion.io import _sha256, load_model

FAST = {"n_states": 6, "n_iter": 10, "random_state": 0}
# --method paper: the reference is the learner's defaults (the paper's pipeline).
FLAGS = ["--method", "paper", "--states", "6", "--iters", "10", "--seed", "0", "--quiet"]
NO_REPORT = [*FLAGS, "--no-report"]

#: A small positions fit, for the tests of the positions method's flags.
POSITIONS = ["--states", "4", "--iters", "3", "--n-init", "1", "--quiet", "--no-report",
             "--method", "keymotion-positions"]  # fmt: skip

_REFS: dict[bytes, KeyMotionLearner] = {}


def _refused(capsys, files, flag, bad_values, expected):
    """``learn`` of a small positions fit refuses each of ``bad_values`` for ``flag``:
    "``flag`` must be ``expected``..., got ``value``"."""
    out = files[0].parent / "refused"
    for bad in bad_values:
        code, _, err = run(capsys, "learn", *files, "--out", out, *POSITIONS, flag, bad)
        assert code == 2 and f"{flag} must be {expected}" in err
        assert f"got {bad!r}" in err


def _npy_files(folder, arrays):
    """``arrays`` saved as ``folder/s0.npy``, ``s1.npy``, ...: their paths."""
    paths = [folder / f"s{i}.npy" for i in range(len(arrays))]
    for path, X in zip(paths, arrays, strict=True):
        np.save(path, X)
    return paths


def reference(arrays):
    """The library's learner on these arrays (cached: several formats share them)."""
    key = b"".join(np.ascontiguousarray(X).tobytes() for X in arrays)
    if key not in _REFS:
        _REFS[key] = KeyMotionLearner(**FAST).fit(arrays)
    return _REFS[key]


def run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def check_learn_outputs(out_dir, names, arrays, learner):
    """keywords.json, frames.csv, documents.json and the model agree with ``learner``."""
    record = json.loads((out_dir / "keywords.json").read_text())
    assert [tuple(r["letters"]) for r in record["keywords"]] == list(learner.keywords_)
    for row, kw in zip(record["keywords"], learner.keywords_, strict=True):
        entry = learner.extraction_.wordlist[kw]
        assert (row["df1"], row["df2"], row["score"]) == (entry.df1, entry.df2, entry.score)
        assert row["occurrences"] == [
            {"session": names[o.session], "start": o.start, "stop": o.stop}
            for o in learner.occurrences_[kw]
        ]
    with (out_dir / "frames.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["session", "frame", "state"]
    # One call for all sessions: decoding is the slow part.
    decoded = learner.model_.decode(
        list(arrays), algorithm=learner.decode, min_duration=learner.min_duration
    )
    for name, X, expected in zip(names, arrays, decoded, strict=True):
        states = [int(r["state"]) for r in rows if r["session"] == name]
        assert [int(r["frame"]) for r in rows if r["session"] == name] == list(range(len(X)))
        assert states[0] == -1  # the first frame has no predecessor
        np.testing.assert_array_equal(states[1:], expected[1:])
    docs = json.loads((out_dir / "documents.json").read_text())
    assert [d["session"] for d in docs["sessions"]] == list(names)
    for d, doc in zip(docs["sessions"], learner.documents_, strict=True):
        assert d["letters"] == list(doc.letters) and d["durations"] == doc.durations.tolist()
        assert d["starts"] == doc.starts.tolist()
        assert [a for seg in d["segments"] for a in seg] == d["letters"]
    meta = json.loads((out_dir / "model.json").read_text())
    assert meta["format"] == "keymotion.model" and meta["sha256"] == _sha256(out_dir / "model.npz")
    saved = load_model(out_dir)
    np.testing.assert_array_equal(
        saved.learner.model_.posterior(arrays[0]), learner.model_.posterior(arrays[0])
    )
    return saved


# --------------------------------------------------------------------------- every format


def test_learn_csv_with_time_column_labels_and_report(
    tmp_path, monkeypatch, capsys, motif, writers
):
    monkeypatch.chdir(tmp_path)
    names = [writers.csv(f"s{i}.csv", X, rate=25.0, label=True) for i, X in enumerate(motif)]
    code, out, err = run(capsys, "learn", *names, "--out", "res", *FLAGS, "--max-keywords", "1")
    assert code == 0, err
    ref = reference(motif)
    assert ref.keywords_
    saved = check_learn_outputs(tmp_path / "res", names, motif, ref)
    assert saved.channels == ("x", "y", "z") and saved.rate == pytest.approx(25.0)
    html = (tmp_path / "res" / "report.html").read_text()
    images = re.findall(r'<img [^>]*src="([^"]*)"', html)
    assert len(images) >= 6
    assert all(src.startswith("data:image/png;base64,") for src in images)
    assert not re.search(r'(src|href)="(?!data:|#)', html)  # nothing outside the file
    assert "<script" not in html and "<link" not in html
    assert f"[{', '.join(map(str, ref.keywords_[0]))}]" in html


def test_learn_csv_without_time_column_takes_the_rate_flag(tmp_path, capsys, motif, writers):
    files = [writers.csv(tmp_path / f"s{i}.csv", X) for i, X in enumerate(motif)]
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "res", *NO_REPORT, "--rate", 50)
    assert code == 0, err
    saved = check_learn_outputs(tmp_path / "res", files, motif, reference(motif))
    assert saved.rate == 50.0
    assert not (tmp_path / "res" / "report.html").exists()


def test_learn_npy_and_npz(tmp_path, capsys, motif):
    npy, npz = [], []
    for i, X in enumerate(motif):
        np.save(tmp_path / f"s{i}.npy", X)
        npy.append(str(tmp_path / f"s{i}.npy"))
        np.savez(tmp_path / f"s{i}.npz", X=X, channels=np.array(["a", "b", "c"]), rate=25.0)
        npz.append(str(tmp_path / f"s{i}.npz"))
    ref = reference(motif)
    assert run(capsys, "learn", *npy, "--out", tmp_path / "a", *NO_REPORT)[0] == 0
    assert load_model(tmp_path / "a").channels == ("ch0", "ch1", "ch2")
    check_learn_outputs(tmp_path / "a", npy, motif, ref)
    assert run(capsys, "learn", *npz, "--out", tmp_path / "b", *NO_REPORT)[0] == 0
    saved = check_learn_outputs(tmp_path / "b", npz, motif, ref)
    assert saved.channels == ("a", "b", "c") and saved.rate == 25.0


def test_learn_c3d_markers_by_name(tmp_path, capsys, motif, writers):
    files = [
        writers.c3d(tmp_path / f"s{i}.c3d", np.stack([X + 50.0, X], axis=1), ["elbow", "hand"])
        for i, X in enumerate(motif)
    ]
    code, _, err = run(
        capsys, "learn", *files, "--markers", "hand", "--out", tmp_path / "r", *NO_REPORT
    )
    assert code == 0, err
    arrays = [X.astype(np.float32).astype(np.float64) for X in motif]  # C3D stores float32
    saved = check_learn_outputs(tmp_path / "r", files, arrays, reference(arrays))
    assert saved.channels == ("hand_x", "hand_y", "hand_z") and saved.units == "mm"
    assert saved.reader["markers"] == ["hand"]


def test_learn_bvh_joint_positions(tmp_path, capsys, motif, writers):
    files = [writers.bvh(tmp_path / f"s{i}.bvh", X) for i, X in enumerate(motif)]
    code, _, err = run(
        capsys, "learn", *files, "--markers", "Hips", "--out", tmp_path / "r", *NO_REPORT
    )
    assert code == 0, err
    saved = check_learn_outputs(tmp_path / "r", files, motif, reference(motif))
    assert saved.channels == ("Hips_x", "Hips_y", "Hips_z") and saved.rate == pytest.approx(25.0)


def test_learn_picks_the_positions_preset_for_point_formats(tmp_path, capsys, motif, writers):
    bvh = [writers.bvh(tmp_path / f"s{i}.bvh", X) for i, X in enumerate(motif)]
    npy = _npy_files(tmp_path, motif)
    args = ["--states", "4", "--iters", "3", "--n-init", "1", "--seed", "0", "--quiet",
            "--no-report"]  # fmt: skip
    stored, notes = {}, {}
    for name, files, extra in (("bvh", bvh, []), ("bvh-default", bvh, ["--method", "keymotion"]),
                               ("npy", npy, [])):  # fmt: skip
        code, _, err = run(capsys, "learn", *files, "--out", tmp_path / name, *args, *extra)
        assert code == 0, err
        stored[name], notes[name] = load_model(tmp_path / name).learner, err
    # BVH joints are positions: the preset that trims occurrences to the movement, and says so.
    assert "bvh files hold point positions" in notes["bvh"]
    assert "--method keymotion-positions is used" in notes["bvh"]
    ref = KeyMotionLearner.from_method(
        "keymotion-positions", n_states=4, n_iter=3, n_init=1, random_state=0
    ).fit(motif)
    pos = stored["bvh"]
    assert (pos.trim, pos.join_repeats, pos.transition_weight) == (0.05, True, 0.0)
    assert pos.occurrences_ == ref.occurrences_
    # Asked for by name, or files that do not say what they hold: the default preset.
    for name in ("bvh-default", "npy"):
        assert stored[name].trim is None and stored[name].transition_weight == 0.5
        assert "point positions" not in notes[name]
    cfg = tmp_path / "c.toml"
    cfg.write_text('method = "keymotion"\n')
    code, _, err = run(capsys, "learn", *bvh, "--out", tmp_path / "c", *args, "--config", cfg)
    assert code == 0 and "point positions" not in err
    assert load_model(tmp_path / "c").learner.trim is None


@pytest.mark.parametrize("kind", ["dlc_csv", "dlc_h5", "sleap"])
def test_learn_pose_estimation_output(tmp_path, capsys, motif, writers, kind):
    arrays = [X[:, [0, 2]] for X in motif]  # a 2-D view: x and height
    files = []
    for i, X in enumerate(arrays):
        xy = np.stack([X + 10.0, X], axis=1)  # two points; learn from "hand" only
        if kind == "sleap":
            files.append(writers.sleap(tmp_path / f"s{i}.h5", xy[:, None], ["head", "hand"]))
        else:
            suffix = "csv" if kind == "dlc_csv" else "h5"
            write = getattr(writers, kind)
            files.append(write(tmp_path / f"s{i}.{suffix}", xy, ["tail", "hand"]))
    args = ["learn", *files, "--markers", "hand", "--rate", 25, "--out", tmp_path / "r"]
    code, _, err = run(capsys, *args, *NO_REPORT)
    assert code == 0, err
    ref = reference(arrays)
    saved = check_learn_outputs(tmp_path / "r", files, arrays, ref)
    assert saved.channels == ("hand_x", "hand_y") and saved.units == "px"


# --------------------------------------------------------------------------- recognize, generate


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory, motif):
    root = tmp_path_factory.mktemp("model")
    files = []
    for i, X in enumerate(motif):
        np.savez(root / f"s{i}.npz", X=X, channels=np.array(["x", "y", "z"]), rate=25.0)
        files.append(str(root / f"s{i}.npz"))
    assert main(["learn", *files, "--out", str(root / "m"), *NO_REPORT]) == 0
    return root / "m"


def test_recognize_matches_the_library(tmp_path, capsys, model_dir, motif, writers):
    ref = reference(motif)
    new = make_motif_sessions(n_per_topic=1, n_frames=300, random_state=5).sessions
    files = [writers.csv(tmp_path / f"new{i}.csv", X, rate=25.0) for i, X in enumerate(new)]
    out = tmp_path / "found.json"
    code, text, err = run(capsys, "recognize", model_dir, *files, "--json", out)
    assert code == 0, err
    record = json.loads(out.read_text())
    assert record["format"] == "keymotion.recognition"
    expected = [[(list(o.keyword), o.start, o.stop) for o in ref.recognize(X)] for X in new]
    got = [
        [(o["keyword"], o["start"], o["stop"]) for o in s["occurrences"]]
        for s in record["sessions"]
    ]
    assert [s["session"] for s in record["sessions"]] == files
    assert got == expected
    assert sum(map(len, expected)) > 0, "the new sessions must contain keywords"
    assert f"{sum(map(len, expected))} keyword occurrence(s) in {len(files)} file(s)" in text
    # The table names the files (not paths cut to fit); the JSON keeps the paths.
    rows = [line for line in text.splitlines() if ".csv" in line]
    assert rows and all("new" in r and str(tmp_path) not in r for r in rows)
    (tmp_path / "b").mkdir()
    twin = writers.csv(tmp_path / "b" / "new0.csv", new[0], rate=25.0)
    code, text, err = run(capsys, "recognize", model_dir, files[0], twin)
    assert code == 0, err
    assert "…" not in text  # same names: whole paths, folded over lines rather than cut
    assert cli._file_labels([str(files[0]), str(twin)]) == [str(files[0]), str(twin)]


def test_recognize_counts_rows_of_the_file_when_the_start_is_missing(
    tmp_path, capsys, model_dir, motif, writers
):
    X = motif[1].copy()
    X[:2, 0] = np.nan
    path = writers.csv(tmp_path / "gap.csv", X, rate=25.0)
    out = tmp_path / "f.json"
    code, _, err = run(capsys, "recognize", model_dir, path, "--json", out, "--quiet")
    assert code == 0, err
    assert "gap.csv: 2 missing sample(s): 2 frame(s) dropped at the start" in err
    got = [
        (o["start"], o["stop"]) for o in json.loads(out.read_text())["sessions"][0]["occurrences"]
    ]
    expected = [(o.start + 2, o.stop + 2) for o in reference(motif).recognize(motif[1][2:])]
    assert got == expected and got


def test_recognize_refuses_other_rate_or_channels(tmp_path, capsys, model_dir, motif, writers):
    path = writers.csv(tmp_path / "fast.csv", motif[0], rate=100.0)
    code, _, err = run(capsys, "recognize", model_dir, path)
    assert code == 2
    assert "fast.csv is sampled at 100 Hz but the model learned at 25 Hz" in err
    path = writers.csv(tmp_path / "other.csv", motif[0], names=("a", "b", "c"), rate=25.0)
    code, _, err = run(capsys, "recognize", model_dir, path)
    assert code == 2 and "other.csv: no channel named 'x'" in err


def test_generate_writes_the_key_motion(tmp_path, capsys, model_dir, motif):
    ref = reference(motif)
    kw = ref.keywords_[0]
    out = tmp_path / "traj.csv"
    code, text, err = run(
        capsys, "generate", model_dir, "--keyword", ",".join(map(str, kw)), "--out", out
    )
    assert code == 0, err
    traj = ref.motion(kw).trajectory
    with out.open() as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["frame", "t", "x", "y", "z"]
    np.testing.assert_array_equal(np.array(rows[1:], dtype=float)[:, 2:], traj)
    np.testing.assert_allclose(np.array(rows[1:], dtype=float)[:, 1], np.arange(len(traj)) / 25.0)
    assert f"{len(traj)} frames" in text
    npy = tmp_path / "traj.npy"
    assert (
        run(capsys, "generate", model_dir, "-k", f"[{' '.join(map(str, kw))}]", "-o", npy)[0] == 0
    )
    np.testing.assert_array_equal(np.load(npy), traj)


def test_generate_unknown_keyword_lists_the_keywords(tmp_path, capsys, model_dir, motif):
    code, _, err = run(
        capsys, "generate", model_dir, "--keyword", "5,5,5", "--out", tmp_path / "t.csv"
    )
    assert code == 2
    first = ",".join(map(str, reference(motif).keywords_[0]))
    assert "[5, 5, 5] is not a keyword of this model; its keywords are: " in err and first in err
    code, _, err = run(
        capsys, "generate", model_dir, "--keyword", "1,2", "--out", tmp_path / "t.txt"
    )
    assert code == 2 and "--out must end in .csv or .npy" in err


# --------------------------------------------------------------------------- config files


def _config_learn(tmp_path, capsys, motif, writers, config_text, suffix, *flags):
    for i, X in enumerate(motif):
        writers.csv(tmp_path / f"s{i}.csv", X, rate=25.0)
    cfg = tmp_path / f"settings.{suffix}"
    cfg.write_text(config_text)
    code, _, err = run(capsys, "learn", "--config", cfg, *flags)
    assert code == 0, err
    return json.loads((tmp_path / "res" / "model.json").read_text())


def test_toml_config_with_flags_overriding(tmp_path, capsys, motif, writers):
    files = ", ".join(f'"s{i}.csv"' for i in range(len(motif)))
    text = f'files = [{files}]\nout = "res"\nstates = 6\niters = 2\nseed = 0\nma = 2\n'
    text += 'report = false\nscore_min = -0.4\nmethod = "paper"\n'
    # Relative paths in the config file are relative to it, not to the working directory.
    meta = _config_learn(
        tmp_path,
        capsys,
        motif,
        writers,
        text,
        "toml",
        "--iters",
        "10",
        "--quiet",
        "--out",
        tmp_path / "res",
    )
    assert meta["learner"]["n_states"] == 6 and meta["learner"]["n_iter"] == 10  # flag wins
    assert meta["learner"]["score_min"] == -0.4  # from the file
    names = [str(tmp_path / f"s{i}.csv") for i in range(len(motif))]
    assert [s["name"] for s in meta["sessions"]] == names
    ref = KeyMotionLearner(**FAST, score_min=-0.4).fit(motif)
    check_learn_outputs(tmp_path / "res", names, motif, ref)


def test_yaml_config_with_flags_overriding(tmp_path, capsys, motif, writers):
    files = "".join(f"  - s{i}.csv\n" for i in range(len(motif)))
    text = f"files:\n{files}out: {tmp_path / 'res'}\nstates: 4\niters: 10\n"
    text += "fit-transitions: true\nreport: false\n"
    text += "decode: viterbi\nmin_duration: 3\n"
    meta = _config_learn(
        tmp_path, capsys, motif, writers, text, "yaml", "--states", "6", "-q", "--method", "paper"
    )
    assert meta["learner"]["n_states"] == 6 and meta["learner"]["fit_transitions"] is True
    assert meta["learner"]["decode"] == "viterbi" and meta["learner"]["min_duration"] == 3
    ref = KeyMotionLearner(**FAST, fit_transitions=True, decode="viterbi", min_duration=3)
    ref.fit(motif)
    names = [str(tmp_path / f"s{i}.csv") for i in range(len(motif))]
    check_learn_outputs(tmp_path / "res", names, motif, ref)


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        (
            "c.toml",
            "states = 'six'\n",
            "c.toml: states = 'six' should be an integer, or 'auto' to choose it.",
        ),
        (
            "c.toml",
            "stats = 3\n",
            "c.toml: unknown setting 'stats'; valid settings are adapt-prior, align, anneal,",
        ),
        ("c.toml", "perform = 'replay'\n", "c.toml: perform = 'replay' should be 'rollout' or"),
        ("c.toml", "states = [\n", "c.toml: is not valid TOML"),
        ("c.yaml", "states: [1,\n", "c.yaml: is not valid YAML"),
        ("c.yaml", "- 1\n- 2\n", "c.yaml: must hold key = value settings"),
        ("c.ini", "states = 3\n", "config files must end in .toml, .yaml or .yml, not .ini"),
    ],
)
def test_bad_config_files(tmp_path, capsys, name, text, message):
    (tmp_path / name).write_text(text)
    code, _, err = run(
        capsys, "learn", "x.csv", "--out", tmp_path / "o", "--config", tmp_path / name
    )
    assert code == 2
    assert message in err
    assert err.count("\n") == 1, err


# --------------------------------------------------------------------------- user errors


def _bad_files(tmp_path, motif, writers):
    """(file, part of the one-line message) for files a user might pass by mistake."""
    (tmp_path / "empty.csv").write_text("")
    (tmp_path / "header.csv").write_text("x,y,z\n")
    (tmp_path / "text.csv").write_text("x,y\n1,2\n3,oops\n4,5\n")
    (tmp_path / "nan.csv").write_text("x,y\n1,\n2,nan\n3,\n")
    (tmp_path / "noheader.csv").write_text("1,2\n3,4\n")
    np.save(tmp_path / "4d.npy", np.zeros((2, 3, 4, 5)))
    np.save(tmp_path / "empty.npy", np.zeros((0, 3)))
    np.savez(tmp_path / "obj.npz", X=np.array([None, 1], dtype=object))
    (tmp_path / "notes.docx").write_text("hello")
    (tmp_path / "broken.c3d").write_bytes(b"\x00" * 64)
    (tmp_path / "broken.bvh").write_text("HIERARCHY\nROOT a\n{\n")
    (tmp_path / "broken.h5").write_bytes(b"not hdf5")
    return [
        ("empty.csv", "is empty; expected a header row"),
        ("header.csv", "has a header (x, y, z) but no data rows"),
        ("text.csv", "line 3, column 'y': 'oops' is not a number"),
        ("nan.csv", "channel(s) y have no valid sample in all 3 frames"),
        ("noheader.csv", "is numbers, not column names; add a header row"),
        ("4d.npy", "holds an array of shape (2, 3, 4, 5); expected (T, D)"),
        ("empty.npy", "has no frames"),
        ("obj.npz", "only plain arrays are read (no pickle)"),
        ("notes.docx", "unknown file type '.docx'; known suffixes are"),
        ("missing.csv", "no such file"),
        ("broken.c3d", "is not a readable C3D file"),
        ("broken.bvh", "has no MOTION section"),
        ("broken.h5", "is not a deeplabcut or sleap file"),
    ]


def test_bad_recording_files_give_one_clear_line(tmp_path, capsys, motif, writers):
    for name, message in _bad_files(tmp_path, motif, writers):
        code, out, err = run(capsys, "learn", tmp_path / name, "--out", tmp_path / "o", *FLAGS)
        assert code == 2, (name, err)
        assert err.startswith(f"keymotion: error: {tmp_path / name}: "), err
        assert message in err, (name, err)
        assert err.count("\n") == 1 and "Traceback" not in err, err
    assert not (tmp_path / "o").exists()


def test_other_user_errors(tmp_path, capsys, motif, writers):
    a = writers.csv(tmp_path / "a.csv", motif[0], rate=25.0)
    b = writers.csv(tmp_path / "b.csv", motif[1], names=("x", "y", "w"), rate=25.0)
    cases = [
        (["learn", a, "--out", tmp_path / "o", "--channels", "x,q"], "a.csv: no channel named 'q'"),
        (["learn", a, b, "--out", tmp_path / "o"], "choose the same ones with --channels"),
        (["learn", a, "--out", tmp_path / "o", "--markers", "hand"], "csv files have no markers"),
        (["learn", a], "no output folder; pass --out DIR"),
        (["learn", "--out", tmp_path / "o"], "no recording files given"),
        (["learn", a, "--out", a], "exists and is not a folder"),
        (
            ["learn", a, "--out", tmp_path / "o", "--states", "0"],
            "n_states must be an integer >= 1, got 0",
        ),
        (
            ["learn", a, "--out", tmp_path / "o", "--constant", "abc"],
            "--constant must be a number or 'none'",
        ),
        (["learn", a, "--out", tmp_path / "o", "--rate", "-5"], "rate must be a positive number"),
        (["recognize", tmp_path / "nowhere", a], "no such model folder"),
        (["report", tmp_path], "is not a keymotion model folder"),
    ]
    for args, message in cases:
        code, _, err = run(capsys, *args, "--quiet")
        assert code == 2, (args, err)
        assert message in err, (args, err)
        assert err.count("\n") == 1 and "Traceback" not in err, err


def test_constant_channel_is_a_clear_error(tmp_path, capsys, motif, writers):
    X = motif[0].copy()
    X[:, 1] = 7.0
    path = writers.csv(tmp_path / "flat.csv", X)
    code, _, err = run(capsys, "learn", path, "--out", tmp_path / "o", *FLAGS)
    assert code == 2
    assert "channel 'y' has the same value (7) in every frame of every file" in err


@pytest.mark.parametrize(
    ("forge", "message"),
    [
        (lambda d: _edit_json(d, version=99), "model format version 99"),
        (lambda d: _edit_json(d, format="x"), "is not a keymotion model (format 'x')"),
        (lambda d: (d / "model.json").write_text("{oops"), "model.json: is not valid JSON"),
        (lambda d: _flip_byte(d / "model.npz"), "model.npz: does not match the checksum"),
        (lambda d: _pickled(d), "cannot be read as plain numeric arrays"),
        (lambda d: _edit_json(d, learner={"n_states": 6}), "inconsistent or forged"),
    ],
)
def test_forged_model_files_give_one_clear_line(
    tmp_path, capsys, model_dir, motif, writers, forge, message
):
    import shutil

    folder = tmp_path / "m"
    shutil.copytree(model_dir, folder)
    forge(folder)
    path = writers.csv(tmp_path / "a.csv", motif[0], rate=25.0)
    for args in (
        ["recognize", folder, path],
        ["generate", folder, "--keyword", "1,2", "--out", tmp_path / "t.csv"],
        ["report", folder],
    ):
        code, _, err = run(capsys, *args)
        assert code == 2, (args, err)
        assert err.startswith("keymotion: error: ") and message in err, err
        assert err.count("\n") == 1 and "Traceback" not in err, err


def _edit_json(folder, **changes):
    meta = json.loads((folder / "model.json").read_text())
    meta.update(changes)
    (folder / "model.json").write_text(json.dumps(meta))


def _flip_byte(path):
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def _pickled(folder):
    npz = folder / "model.npz"
    with np.load(npz) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["A"] = np.array([{"evil": 1}], dtype=object)
    np.savez(npz, **arrays)
    _edit_json(folder, sha256=_sha256(npz))


# --------------------------------------------------------------------------- missing samples, quiet


def test_missing_samples_are_reported_and_interpolated(tmp_path, capsys, motif, writers):
    arrays = [X.copy() for X in motif]
    arrays[2][100:104, 2] = np.nan
    files = [writers.csv(tmp_path / f"s{i}.csv", X, rate=25.0) for i, X in enumerate(arrays)]
    code, out, err = run(capsys, "learn", *files, "--out", tmp_path / "r", *NO_REPORT)
    assert code == 0, err
    assert out == ""
    assert err == (
        f"keymotion: note: {files[2]}: 4 missing sample(s): 1 gap(s) of up to 4 frame(s) "
        "interpolated linearly.\n"
    )
    filled = [X.copy() for X in motif]
    filled[2][100:104, 2] = np.linspace(motif[2][99, 2], motif[2][104, 2], 6)[1:5]
    saved = check_learn_outputs(tmp_path / "r", files, filled, KeyMotionLearner(**FAST).fit(filled))
    np.testing.assert_allclose(saved.training_data()[2], filled[2])
    assert saved.sessions[2].missing["gaps"] == [{"channel": "z", "start": 100, "stop": 104}]


def test_dropped_start_rows_shift_reported_frames_to_file_rows(tmp_path, capsys, motif, writers):
    arrays = [X.copy() for X in motif]
    arrays[0][:3, 0] = np.nan
    files = [writers.csv(tmp_path / f"s{i}.csv", X, rate=25.0) for i, X in enumerate(arrays)]
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "r", *NO_REPORT)
    assert code == 0, err
    assert "3 frame(s) dropped at the start" in err
    kept = [motif[0][3:], *motif[1:]]
    ref = KeyMotionLearner(**FAST).fit(kept)
    record = json.loads((tmp_path / "r" / "keywords.json").read_text())
    for row, kw in zip(record["keywords"], ref.keywords_, strict=True):
        shift = [3] + [0] * (len(motif) - 1)
        assert row["occurrences"] == [
            {
                "session": files[o.session],
                "start": o.start + shift[o.session],
                "stop": o.stop + shift[o.session],
            }
            for o in ref.occurrences_[kw]
        ]
    with (tmp_path / "r" / "frames.csv").open() as f:
        states = [int(r["state"]) for r in csv.DictReader(f) if r["session"] == files[0]]
    assert len(states) == 300 and states[:4] == [-1] * 4
    np.testing.assert_array_equal(states[4:], ref.model_.decode(kept[0])[1:])


def test_quiet_silences_progress_and_tables(tmp_path, capsys, monkeypatch, motif, writers):
    seen = []

    class Spy(KeyMotionLearner):
        def fit(self, sessions, groups=None):
            seen.append(self.progress)
            return super().fit(sessions, groups=groups)

    monkeypatch.setattr(cli, "KeyMotionLearner", Spy)
    files = [writers.csv(tmp_path / f"s{i}.csv", X, rate=25.0) for i, X in enumerate(motif)]
    base = ["learn", *files, "--states", "6", "--iters", "10", "--no-report"]
    code, out, err = run(capsys, *base, "--out", tmp_path / "a", "--quiet")
    assert code == 0 and out == "" and err == ""
    code, out, _ = run(capsys, *base, "--out", tmp_path / "b")
    assert code == 0
    assert "keymotion learn: 9 sessions, 2700 frames (3 channels at 25 Hz)" in " ".join(out.split())
    assert "Keywords" in out
    assert seen == [False, True]


# --------------------------------------------------------------------------- report, formats, help


def test_report_command_redraws(tmp_path, capsys, model_dir):
    out = tmp_path / "r.html"
    code, text, err = run(
        capsys, "report", model_dir, "--out", out, "--session", "2", "--max-keywords", "0"
    )
    assert code == 0, err
    html = out.read_text()
    assert "s2.npz" in html and "<img" in html
    code, _, err = run(capsys, "report", model_dir, "--out", out, "--session", "nope")
    assert code == 2 and "no training session 'nope'" in err


def test_formats_lists_every_reader(capsys):
    code, out, _ = run(capsys, "formats")
    assert code == 0
    for name in ("csv", "npy", "npz", "c3d", "bvh", "deeplabcut", "sleap"):
        assert name in out
    # the extra to install is printed, not eaten as rich markup
    assert "keymotion[formats]" in out.replace("\n", "").replace("│", "").replace(" ", "")


@pytest.mark.parametrize("command", ["learn", "recognize", "generate", "report", "formats"])
def test_help(capsys, command):
    code, out, _ = run(capsys, command, "--help")
    assert code == 0 and "Usage" in out
    if command == "learn":  # defaults are shown, not eaten as rich markup
        assert "(default: 10)" in out and "(default: 0.964)" in out


def test_evaluate_help_names_every_method(capsys):
    from keymotion.evaluate import METHODS

    code, out, _ = run(capsys, "evaluate", "--help")
    flat = " ".join(out.replace("│", " ").split())
    assert code == 0
    for m in METHODS:  # the help lists the keys by hand; this keeps it in step
        assert re.search(rf"(?<![\w-]){re.escape(m.key)}(?![\w-])", flat), m.key
    assert "keymotion[baselines]" in flat.replace(" ", "")


# --------------------------------------------------------------------------- --states auto


def test_states_auto_picks_the_selection_best_and_shows_the_curve(tmp_path, capsys, motif):
    from keymotion.selection import select_n_states

    files = _npy_files(tmp_path, motif[:4])
    out = tmp_path / "out"
    code, stdout, err = run(
        capsys, "learn", *files, "--out", out, "--states", "auto", "--state-candidates",
        "2,3,5", "--iters", "5", "--seed", "0", "--no-report", "--method", "paper",
    )  # fmt: skip
    assert code == 0, err
    expected = select_n_states(list(motif[:4]), (2, 3, 5), n_iter=5, random_state=0)
    record = json.loads((out / "selection.json").read_text())
    assert record["best"] == expected.best and record["candidates"] == [2, 3, 5]
    np.testing.assert_allclose(record["heldout"], expected.heldout)
    np.testing.assert_allclose(record["bic"], expected.bic)
    assert json.loads((out / "model.json").read_text())["learner"]["n_states"] == expected.best
    assert "held-out" in stdout and f"M = {expected.best}" in stdout
    assert ("is the largest of --state-candidates" in err) == (expected.best == 5)
    code, _, err = run(
        capsys, "learn", *files, "--out", tmp_path / "edge", "--states", "auto",
        "--state-candidates", "1,2", "--iters", "5", "--seed", "0", "--no-report",
        "--method", "paper",
    )  # fmt: skip
    assert code == 0 and "M = 2 is the largest of --state-candidates" in err
    assert "--state-candidates 2,3,4" in err
    assert run(capsys, "report", out)[0] == 0
    assert 'alt="number-of-states selection curve"' in (out / "report.html").read_text()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--states", "many"], "--states 'many' should be a whole number of states or 'auto'"),
        (["--states", "auto", "--state-candidates", "3,x"], "comma-separated integers"),
        (["--states", "auto", "--selection", "aic"], "'heldout' or 'bic'"),
    ],
)
def test_states_auto_bad_values(tmp_path, capsys, motif, args, message):
    np.save(tmp_path / "a.npy", motif[0])
    code, _, err = run(capsys, "learn", tmp_path / "a.npy", "--out", tmp_path / "o", *args)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_default_method_is_the_keymotion_preset_and_flags_override_it(tmp_path, capsys, motif):
    files = _npy_files(tmp_path, motif)
    out = tmp_path / "km"
    code, _, err = run(capsys, "learn", *files, "--out", out, "--states", "6", "--iters", "10",
                       "--seed", "0", "--quiet", "--no-report")  # fmt: skip
    assert code == 0, err
    learner = KeyMotionLearner.from_method("keymotion", min_state=0, **FAST).fit(motif)
    assert learner.keywords_, "the test data must give MDL keywords"
    saved = check_learn_outputs(out, [str(f) for f in files], motif, learner)
    assert saved.learner.n_init == 3 and saved.learner.extractor == "mdl"
    topical = ["--states", "6", "--iters", "10", "--quiet", "--no-report", "--criterion", "topical"]
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "t", *topical)
    assert code == 0, err
    assert load_model(tmp_path / "t").learner.chunker == {"criterion": "topical", "phrases": True}
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "s", *topical, "--shift")
    assert code == 0, err
    shifted = load_model(tmp_path / "s").learner
    assert shifted.chunker == {"criterion": "topical", "phrases": True, "shift": True}
    assert shifted.extraction_.config.shift
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "x", "--extractor", "bpe")
    assert code == 2 and "--extractor: extractor = 'bpe' should be 'umemura' or 'mdl'" in err
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "x", "--method", "best")
    assert code == 2 and "--method 'best' should be one of paper, keymotion" in err


def test_mean_duration_and_transition_prior_reach_the_model(tmp_path, capsys, motif):
    from keymotion.sarm import self_transition_for

    files = _npy_files(tmp_path, motif[:4])
    args = ["--states", "4", "--iters", "5", "--quiet", "--no-report", "--mean-duration", "0.5",
            "--transition-prior", "200"]  # fmt: skip
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "m", "--rate", "25", *args)
    assert code == 0, err
    learner = load_model(tmp_path / "m").learner
    assert learner.self_transition == pytest.approx(self_transition_for(0.5, 25.0))  # 0.92
    assert learner.transition_prior == 200.0 and learner.fit_transitions
    assert learner.transition_weight == 0.0  # the pseudo-counts replace the preset's weight
    ref = KeyMotionLearner.from_method(
        "keymotion", rate=25.0, n_states=4, n_iter=5, random_state=0,
        self_transition=self_transition_for(0.5, 25.0), transition_prior=200.0,
    ).fit(motif[:4])  # fmt: skip
    np.testing.assert_allclose(learner.model_.params_.Z, ref.model_.params_.Z)
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "n", *args)
    assert code == 2 and "--mean-duration needs the frame rate" in err


def test_method_presets_and_transition_weight_reach_the_model(tmp_path, capsys, motif):
    files = _npy_files(tmp_path, motif[:4])
    args = ["--states", "4", "--iters", "3", "--n-init", "1", "--quiet", "--no-report"]

    def reference(**kwargs):  # the library with the flags above; .npy files give no rate
        return KeyMotionLearner.from_method(
            "keymotion", min_state=0, n_states=4, n_iter=3, n_init=1, random_state=0, **kwargs
        ).fit(motif[:4])

    stored = {}
    for name, extra in (("default", []), ("positions", ["--method", "keymotion-positions"]),
                        ("weight", ["--transition-weight", "2"]),
                        ("random", ["--init", "random"]), ("window", ["--init-window", "7"]),
                        ("words", ["--no-phrases"]), ("paper", ["--method", "paper"]),
                        ("ll", ["--restart-criterion", "likelihood"]),
                        ("umemura", ["--extractor", "umemura"]),
                        ("spelled", ["--method", "keymotion-positions", "--no-group-variants"]),
                        ("grouped", ["--group-variants"]),
                        ("own", ["--method", "keymotion-positions", "--no-joined-motions"]),
                        ("unaligned", ["--method", "keymotion-positions", "--no-align"]),
                        ("bouted", ["--method", "keymotion-positions", "--no-bouts"]),
                        ("shapes", ["--method", "keymotion-positions", "--no-merge-shapes"]),
                        ("letters", ["--method", "keymotion-positions", "--verify-shape", "none"]),
                        ("strict", ["--method", "keymotion-positions", "--verify-shape", "1.5"]),
                        ("aligned", ["--method", "keymotion-positions", "--align"]),
                        ("rolled", ["--method", "keymotion-positions", "--perform", "rollout"]),
                        ("exemplar", ["--perform", "exemplar"]),
                        ("apart", ["--method", "keymotion-positions", "--no-join-repeats"]),
                        ("whole", ["--trim", "0.05", "--join-repeats",
                                   "--joined-motions"]),
                        ("gap", ["--method", "keymotion-positions",
                                 "--join-gap", "3"]),
                        ("rest", ["--method", "keymotion-positions",
                                  "--join-gap", "3", "--split-rest", "4"])):  # fmt: skip
        code, _, err = run(capsys, "learn", *files, "--out", tmp_path / name, *args, *extra)
        assert code == 0, err
        stored[name] = load_model(tmp_path / name).learner
    assert stored["default"].transition_weight == 0.5 and stored["default"].trim is None
    pos = stored["positions"]
    assert (pos.transition_weight, pos.trim, pos.join_repeats) == (0.0, 0.05, True)
    assert [stored[k].group_variants for k in ("default", "positions", "spelled", "grouped")] == [
        False, True, False, True
    ]  # fmt: skip
    assert [stored[k].align for k in ("default", "positions", "unaligned", "aligned")] == [
        False, False, False, True
    ]  # fmt: skip
    assert stored["aligned"].templates_ and not stored["unaligned"].templates_
    # bouts: on for positions, off by flag (what they do: tests/test_bouts.py)
    assert stored["positions"].bouts and not stored["bouted"].bouts
    assert not stored["default"].bouts
    assert stored["positions"].merge_shapes and not stored["shapes"].merge_shapes
    assert not stored["bouted"].merge_shapes and not stored["default"].merge_shapes
    # recognised where it looks like the key motion: on for positions, off by flag and
    # with the rollout (it compares with the exemplar)
    verify = ("default", "positions", "letters", "strict", "rolled", "exemplar")
    assert [stored[k].verify_shape for k in verify] == [None, 2.0, None, 1.5, None, None]
    # key motions of two shapes split: on for positions, off with the rollout
    assert [stored[k].split_shapes for k in verify] == [None, 0.5, 0.5, 0.5, None, None]
    assert stored["positions"].shape_spreads_ and not stored["letters"].shape_spreads_
    names = ("default", "positions", "rolled", "exemplar")
    assert [stored[k].perform for k in names] == ["rollout", "exemplar", "rollout", "exemplar"]
    sources = {k: {m.source for m in stored[k].motions_.values()} for k in names}
    assert sources["rolled"] == sources["default"] == {"rollout"}
    assert sources["exemplar"] == {"exemplar"}  # every keyword has occurrences to perform
    # --no-join-repeats turns the preset's joined motions off (they need joined occurrences)
    names = ("default", "positions", "own", "apart", "whole")
    assert [stored[k].joined_motions for k in names] == [False, True, False, False, True]
    assert [stored[k].join_gap for k in ("default", "positions", "gap")] == [0, 0, 3]
    # the positions preset chooses the rest; a --join-gap given by hand replaces it
    assert [stored[k].split_rest for k in ("default", "positions", "gap", "rest")] == [
        0, "auto", 0, 4
    ]  # fmt: skip
    assert stored["positions"].rest_curve_ is not None and stored["gap"].rest_curve_ is None
    # both keymotion presets number the letters by use; the paper's pipeline does not
    assert [stored[k].sort_states for k in ("default", "positions", "paper")] == [
        True, True, False
    ]  # fmt: skip
    weights = np.concatenate(stored["default"].model_.posterior(motif[:4])).sum(axis=0)
    assert np.all(np.diff(weights) <= 1e-6 * weights.sum())  # letter 0 the most used
    ref = reference(group_variants=True)
    assert stored["grouped"].variants_ == ref.variants_
    assert stored["grouped"].occurrences_ == ref.occurrences_
    ref = reference(transition_weight=2.0)
    np.testing.assert_allclose(stored["weight"].model_.params_.Z, ref.model_.params_.Z)
    assert [stored[k].init for k in ("default", "positions", "random", "paper")] == [
        "windows", "windows", "random", "random"
    ]  # fmt: skip
    assert stored["default"].init_window is None and stored["window"].init_window == 7
    assert [stored[k].restart_criterion for k in ("default", "positions", "paper", "ll",
                                                   "umemura")] == [
        "description_length", "description_length", "likelihood", "likelihood", "likelihood"
    ]  # fmt: skip
    ref = reference(restart_criterion="likelihood")
    assert stored["ll"].keywords_ == ref.keywords_
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "x", *args,
                       "--restart-criterion", "aic")  # fmt: skip
    assert code == 2 and "'likelihood' or 'description_length'" in err
    assert [stored[k].chunker for k in ("default", "positions", "words")] == [
        {"criterion": "gain", "phrases": p} for p in (True, False, False)
    ]  # fmt: skip
    ref = reference(chunker={"criterion": "gain", "phrases": False})
    assert stored["words"].keywords_ == ref.keywords_
    assert stored["words"].occurrences_ == ref.occurrences_
    for name, kwargs in (("random", {"init": "random"}), ("window", {"init_window": 7})):
        ref = reference(**kwargs)
        np.testing.assert_allclose(stored[name].model_.params_.A, ref.model_.params_.A)
    assert not np.allclose(stored["random"].model_.params_.A, stored["default"].model_.params_.A)
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "x", *args, "--init", "pca")
    assert code == 2 and "'pca'" in err
    from keymotion.cli import Init
    from keymotion.sarm import INITS

    assert tuple(Init) == INITS  # the command line offers exactly the library's choices
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "x", *args,
                       "--transition-weight", "1", "--transition-prior", "10")  # fmt: skip
    assert code == 2 and "give one of them" in err


def test_learn_trim_flag_trims_occurrences_like_the_library(tmp_path, capsys, motif):
    files = []
    for i, X in enumerate(motif):
        np.save(tmp_path / f"s{i}.npy", X)
        files.append(tmp_path / f"s{i}.npy")
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "t", *NO_REPORT, "--trim", 0.05)
    assert code == 0, err
    saved = load_model(tmp_path / "t").learner
    ref = KeyMotionLearner(**FAST, trim=0.05).fit(motif)
    assert saved.trim == 0.05 and saved.occurrences_ == ref.occurrences_
    assert saved.occurrences_ != reference(motif).occurrences_, "trimming changed nothing here"
    code, _, err = run(
        capsys, "learn", *files, "--out", tmp_path / "j", *NO_REPORT, "--trim", 0.05,
        "--join-repeats",
    )  # fmt: skip
    assert code == 0, err
    saved = load_model(tmp_path / "j").learner
    ref = KeyMotionLearner(**FAST, trim=0.05, join_repeats=True).fit(motif)
    assert saved.join_repeats and saved.occurrences_ == ref.occurrences_
    for bad in ("2", "fast"):
        code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "u", *NO_REPORT,
                           "--trim", bad)  # fmt: skip
        assert code == 2 and "--trim must be a fraction" in err and f"got {bad!r}" in err


def test_sort_states_flag_numbers_the_letters_like_the_library(tmp_path, capsys, motif):
    files = []
    for i, X in enumerate(motif):
        np.save(tmp_path / f"s{i}.npy", X)
        files.append(tmp_path / f"s{i}.npy")
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "s", *NO_REPORT,
                       "--sort-states")  # fmt: skip
    assert code == 0, err
    saved = load_model(tmp_path / "s").learner
    ref = KeyMotionLearner(**FAST, sort_states=True).fit(motif)
    letters = [d.letters for d in saved.documents_]
    assert saved.sort_states and letters == [d.letters for d in ref.documents_]
    assert letters != [d.letters for d in reference(motif).documents_], "nothing renamed here"


def test_learn_trim_none_switches_the_positions_presets_trim_off(tmp_path, capsys, motif):
    files = _npy_files(tmp_path, motif)
    args = ["--states", "4", "--iters", "3", "--n-init", "1", "--seed", "0", "--quiet",
            "--no-report"]  # fmt: skip
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "p", *args,
                       "--method", "keymotion-positions", "--trim", "None")  # fmt: skip
    assert code == 0, err
    saved = load_model(tmp_path / "p").learner
    # joining needs trimmed spans, a bout rests, and the noise floor is what the trim calls still
    assert (saved.trim, saved.join_repeats, saved.bouts, saved.noise_floor) == (
        None, False, False, None)  # fmt: skip
    ref = KeyMotionLearner.from_method(
        "keymotion-positions", n_states=4, n_iter=3, n_init=1, random_state=0,
        trim=None, join_repeats=False, bouts=False, noise_floor=None,
    ).fit(motif)  # fmt: skip
    assert saved.occurrences_ == ref.occurrences_
    trimmed = KeyMotionLearner.from_method(
        "keymotion-positions", n_states=4, n_iter=3, n_init=1, random_state=0
    ).fit(motif)
    assert trimmed.occurrences_ != ref.occurrences_, "the preset's trim changed nothing here"
    # Asked for together, joining without trimming is refused with the library's reason.
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "j", *args,
                       "--method", "keymotion-positions", "--trim", "none",
                       "--join-repeats")  # fmt: skip
    assert code == 2 and "join_repeats=True needs trim" in err
    # A config file says it the same way (TOML has no null).
    cfg = tmp_path / "c.toml"
    cfg.write_text('method = "keymotion-positions"\ntrim = "none"\n')
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "c", *args, "--config", cfg)
    assert code == 0, err
    assert load_model(tmp_path / "c").learner.occurrences_ == ref.occurrences_
    cfg.write_text("trim = 1.5\n")
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "d", *args, "--config", cfg)
    assert code == 2 and "trim must be a fraction" in err and "1.5" in err


def test_min_state_sets_viterbi_and_the_shortest_run_in_frames(tmp_path, capsys, motif):
    files = _npy_files(tmp_path, motif[:4])
    args = ["--states", "4", "--iters", "3", "--n-init", "1", "--quiet", "--no-report"]
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "m", "--rate", "25",
                       "--min-state", "0.3", *args)  # fmt: skip
    assert code == 0, err
    learner = load_model(tmp_path / "m").learner
    assert learner.decode == "viterbi" and learner.min_duration == 8  # round(0.3 * 25)
    runs = [d.durations[1:-1] for d in learner.documents_ if len(d.durations) > 2]
    assert runs and min(int(r.min()) for r in runs if r.size) >= 8  # inner runs obey it
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "n", "--min-state", "0.3",
                       *args)  # fmt: skip
    assert code == 2 and "--min-state needs the frame rate" in err
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "n", "--rate", "25",
                       "--min-state", "0.3", "--min-duration", "4", *args)  # fmt: skip
    assert code == 2 and "give one of them" in err
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "n", "--rate", "25",
                       "--min-state", "0.3", "--decode", "map", *args)  # fmt: skip
    assert code == 2 and "drop --decode map" in err


def test_the_keymotion_presets_shortest_state_needs_the_rate_and_yields_to_frames(
    tmp_path, capsys, motif
):
    files = _npy_files(tmp_path, motif[:4])
    args = ["--states", "4", "--iters", "3", "--n-init", "1", "--quiet", "--no-report"]
    decoded = {}
    for name, extra in (("default", ["--rate", "25"]), ("slow", ["--rate", "10"]),
                        ("no-rate", []), ("off", ["--rate", "25", "--min-state", "0"]),
                        ("map", ["--rate", "25", "--decode", "map"]),
                        ("frames", ["--rate", "25", "--decode", "viterbi", "--min-duration", "4"]),
                        ("positions", ["--rate", "25", "--method", "keymotion-positions"]),
                        ("paper", ["--rate", "25", "--method", "paper"])):  # fmt: skip
        code, _, err = run(capsys, "learn", *files, "--out", tmp_path / name, *args, *extra)
        assert code == 0, err
        learner = load_model(tmp_path / name).learner
        decoded[name] = (learner.decode, learner.min_duration)
        assert ("shortest state (0.5 s) is not applied" in err) == (name == "no-rate"), err
    assert decoded == {
        "default": ("viterbi", 12), "slow": ("viterbi", 5), "no-rate": ("map", 1),
        "off": ("map", 1), "map": ("map", 1), "frames": ("viterbi", 4),
        "positions": ("map", 1), "paper": ("map", 1),
    }  # fmt: skip
    ref = KeyMotionLearner.from_method(
        "keymotion", rate=25.0, n_states=4, n_iter=3, n_init=1, random_state=0
    ).fit(motif[:4])
    assert load_model(tmp_path / "default").learner.keywords_ == ref.keywords_
    loud = [a for a in args if a != "--quiet"]
    code, out, err = run(capsys, "learn", *files, "--out", tmp_path / "v", "--rate", "25", *loud)
    assert code == 0, err
    assert "4 states (each at least 12 frames, 0.48 s)" in " ".join(out.split())
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "x", "--rate", "25",
                       "--min-state", "-1", *args)  # fmt: skip
    assert code == 2 and "--min-state must be a finite number of seconds" in err and "-1" in err


def test_rest_sets_the_cut_and_the_join_in_frames(tmp_path, capsys, motif):
    files = _npy_files(tmp_path, motif[:4])
    args = ["--states", "4", "--iters", "3", "--n-init", "1", "--quiet", "--no-report"]
    pos = ["--method", "keymotion-positions", *args]
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "r", "--rate", "25",
                       "--rest", "0.5", *pos)  # fmt: skip
    assert code == 0, err
    learner = load_model(tmp_path / "r").learner
    assert (learner.split_rest, learner.join_gap) == (12, 11)  # round(0.5 * 25), one less
    loud = [a for a in pos if a != "--quiet"]
    code, out, err = run(capsys, "learn", *files, "--out", tmp_path / "a", "--rest", "auto", *loud)
    assert code == 0, err  # no rate needed: chosen in frames
    assert "rest chosen from the data" in out
    chosen = load_model(tmp_path / "a").learner
    assert chosen.split_rest == "auto" and chosen.rest_curve_ is not None
    assert chosen.join_gap_ == max(chosen.split_rest_ - 1, 0)
    # with bouts, the rest that ends a movement is chosen too, and said
    assert chosen.bouts and chosen.bout_rest_curve_ is not None
    assert f"movements end at rests of {chosen.bout_rest_} frames or more" in out
    for extra, message in ((["--rate", "25", "--join-gap", "3"], "drop --join-gap or --rest"),
                           ([], "--rest needs the frame rate"),
                           (["--rate", "25", "--rest", "0"], "a time in seconds > 0"),
                           (["--rest", "soon"], "seconds or 'auto'")):  # fmt: skip
        code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "n", "--rest", "0.5",
                           *extra, *pos)  # fmt: skip
        assert code == 2 and message in err, err
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "n", "--rate", "25",
                       "--rest", "0.5", *args)  # fmt: skip
    assert code == 2 and "--rest needs --trim and --join-repeats" in err


@pytest.mark.parametrize(
    ("flag", "value", "bad", "message"),
    [
        ("adapt-prior", 5.0, -1, "adapt_prior must be None or a finite number >= 0"),
        ("anneal", 0.1, 2, "anneal must be None (plain EM) or the starting inverse"),
    ],
)
def test_fit_flags_fit_like_the_library_and_are_saved(
    tmp_path, capsys, motif, flag, value, bad, message
):
    """--adapt-prior (every file read with its own states) and --anneal (annealed EM)."""
    files = []
    for i, X in enumerate(motif):
        np.save(tmp_path / f"s{i}.npy", X)
        files.append(tmp_path / f"s{i}.npy")
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "a", *NO_REPORT,
                       f"--{flag}", value)  # fmt: skip
    assert code == 0, err
    saved = load_model(tmp_path / "a").learner
    name = flag.replace("-", "_")
    ref = KeyMotionLearner(**FAST, **{name: value}).fit(motif)
    letters = [d.letters for d in saved.documents_]
    assert getattr(saved, name) == value and letters == [d.letters for d in ref.documents_]
    assert getattr(saved.model_, name) == value  # the loaded SARM keeps it too
    assert letters != [d.letters for d in reference(motif).documents_], f"--{flag} did nothing"
    if flag == "anneal":  # the summary says how EM ran
        loud = [f for f in NO_REPORT if f != "--quiet"]
        code, out, _ = run(capsys, "learn", *files, "--out", tmp_path / "c", *loud,
                           "--anneal", value)  # fmt: skip
        assert code == 0 and "10 EM iterations (annealed from 0.1) in" in " ".join(out.split())
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "b", *NO_REPORT,
                       f"--{flag}", bad)  # fmt: skip
    assert code != 0 and message in err


def test_group_by_gives_files_with_one_name_one_version_like_the_library(tmp_path, capsys, motif):
    files, people = [], []
    for i, X in enumerate(motif):
        person = f"p{i % 3}"
        np.save(tmp_path / f"{person}_take{i}.npy", X)
        files.append(tmp_path / f"{person}_take{i}.npy")
        people.append(person)
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "a", *NO_REPORT,
                       "--adapt-prior", 5, "--group-by", "^(p[0-9]+)_")  # fmt: skip
    assert code == 0, err
    assert "--group-by: 3 groups: p0 (3 files), p1 (3 files), p2 (3 files)." in err
    saved = load_model(tmp_path / "a")
    assert saved.metadata["fit"]["session_groups"] == people  # how the model was fitted
    letters = [d.letters for d in saved.learner.documents_]
    ref = KeyMotionLearner(**FAST, adapt_prior=5.0).fit(motif, groups=people)
    assert letters == [d.letters for d in ref.documents_]
    per_file = KeyMotionLearner(**FAST, adapt_prior=5.0).fit(motif)
    assert letters != [d.letters for d in per_file.documents_], "the groups changed nothing"
    for extra, message in ((["--group-by", "^(p[0-9]+)_"], "needs --adapt-prior"),
                           (["--adapt-prior", "5", "--group-by", "^q"],
                            "does not match the file name 'p0_take0.npy'"),
                           (["--adapt-prior", "5", "--group-by", "(p"],
                            "is not a regular expression")):  # fmt: skip
        code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "b", *NO_REPORT, *extra)
        assert code != 0 and message in err, err


def test_verify_shape_flag_and_config_are_checked(tmp_path, capsys, motif):
    files = _npy_files(tmp_path, motif)
    args = POSITIONS
    _refused(capsys, files, "--verify-shape", ("0", "-2", "inf", "wide"), "a positive number")
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "r", *args,
                       "--perform", "rollout", "--verify-shape", "2")  # fmt: skip
    assert code == 2 and "needs perform='exemplar'" in err
    cfg = tmp_path / "c.toml"
    cfg.write_text('method = "keymotion-positions"\nverify-shape = 3\n')
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "c", *args[:8], "--config",
                       cfg)  # fmt: skip
    assert code == 0, err
    assert load_model(tmp_path / "c").learner.verify_shape == 3.0
    cfg.write_text('verify-shape = "none"\n')
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "n", *args, "--config", cfg)
    assert code == 0, err
    assert load_model(tmp_path / "n").learner.verify_shape is None
    cfg.write_text("verify-shape = -1\n")
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "d", *args, "--config", cfg)
    assert code == 2 and "verify-shape must be a positive number" in err


def test_split_shapes_flag_and_config_are_checked(tmp_path, capsys, motif):
    files = _npy_files(tmp_path, motif)
    args = POSITIONS
    _refused(capsys, files, "--split-shapes", ("0", "1", "-0.5", "inf", "wide"), "the silhouette")
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "r", *args,
                       "--perform", "rollout", "--split-shapes", "0.5")  # fmt: skip
    assert code == 2 and "needs perform='exemplar'" in err
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "s", *args,
                       "--split-shapes", "0.5")  # fmt: skip
    assert code == 0, err
    learned = load_model(tmp_path / "s").learner
    reference = KeyMotionLearner.from_method(
        "keymotion-positions", n_states=4, n_iter=3, n_init=1, random_state=0, split_shapes=0.5
    ).fit(motif)
    assert learned.split_shapes == 0.5 and learned.keywords_ == reference.keywords_
    assert learned.split_from_ == reference.split_from_
    assert learned.misread_ == reference.misread_
    cfg = tmp_path / "c.toml"
    cfg.write_text('split-shapes = "none"\n')
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "n", *args, "--config", cfg)
    assert code == 0, err
    assert load_model(tmp_path / "n").learner.split_shapes is None
    cfg.write_text("split-shapes = 2\n")
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "d", *args, "--config", cfg)
    assert code == 2 and "split-shapes must be the silhouette" in err


def test_noise_floor_flag_and_config_are_checked(tmp_path, capsys, motif):
    files = _npy_files(tmp_path, motif)
    args = POSITIONS
    _refused(
        capsys, files, "--noise-floor", ("-1", "inf", "nan", "loud"), "'auto', a noise level >= 0"
    )
    for given, expected in (("auto", "auto"), ("0.4", 0.4), ("none", None)):
        code, _, err = run(capsys, "learn", *files, "--out", tmp_path / given, *args,
                           "--noise-floor", given)  # fmt: skip
        assert code == 0, err
        learned = load_model(tmp_path / given).learner
        reference = KeyMotionLearner.from_method(
            "keymotion-positions", n_states=4, n_iter=3, n_init=1, random_state=0,
            noise_floor=expected,
        ).fit(motif)  # fmt: skip
        assert learned.noise_floor == expected
        assert learned.noise_floor_ == reference.noise_floor_
        assert learned.keywords_ == reference.keywords_
        np.testing.assert_allclose(learned.model_.params_.Q, reference.model_.params_.Q)
    # --states auto fits its candidates with the same floor
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "sel", *args[2:],
                       "--states", "auto", "--state-candidates", "3,4", "--noise-floor",
                       "auto")  # fmt: skip
    assert code == 0, err
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "t", *args,
                       "--trim", "none", "--noise-floor", "auto")  # fmt: skip
    assert code == 2 and "--noise-floor auto measures the noise from what --trim calls" in err
    # The preset's floor (keymotion-positions: 'auto') is the default, and goes with the trim.
    loud = [a for a in args if a != "--quiet"]
    code, out, err = run(capsys, "learn", *files, "--out", tmp_path / "p", *loud)
    assert code == 0, err
    assert load_model(tmp_path / "p").learner.noise_floor == "auto"
    floor = load_model(tmp_path / "p").learner.noise_floor_
    assert f"noise floor under the states: {floor:.3g} per channel" in out
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "u", *args, "--trim", "none")
    assert code == 0, err
    assert load_model(tmp_path / "u").learner.noise_floor is None
    cfg = tmp_path / "c.toml"
    cfg.write_text('noise-floor = "auto"\n')
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "c", *args, "--config", cfg)
    assert code == 0, err
    assert load_model(tmp_path / "c").learner.noise_floor == "auto"
    cfg.write_text("noise-floor = -2\n")
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "d", *args, "--config", cfg)
    assert code == 2 and "noise-floor must be 'auto'" in err


def test_rest_anchor_flag_is_seconds_of_rest_and_is_checked(tmp_path, capsys, motif):
    files = _npy_files(tmp_path, motif)
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "r", *POSITIONS,
                       "--rate", "25", "--rest-anchor", "1")  # fmt: skip
    assert code == 0, err
    learned = load_model(tmp_path / "r").learner
    reference = KeyMotionLearner.from_method(
        "keymotion-positions", n_states=4, n_iter=3, n_init=1, random_state=0, rest_anchor=25,
    ).fit(motif)  # fmt: skip
    assert learned.rest_anchor == 25 and learned.model_.rest_anchor == 25
    assert learned.keywords_ == reference.keywords_
    loud = [a for a in POSITIONS if a != "--quiet"]
    code, out, err = run(capsys, "learn", *files, "--out", tmp_path / "l", *loud, "--rate", "25",
                         "--rest-anchor", "1")  # fmt: skip
    assert code == 0, err
    assert "relative to the rest posture, anchored at rests of 25 frames (1.00 s)" in " ".join(
        out.split()
    )
    np.testing.assert_allclose(learned.model_.params_.A, reference.model_.params_.A)
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "n", *POSITIONS,
                       "--rest-anchor", "1")  # fmt: skip
    assert code == 2 and "--rest-anchor needs the frame rate" in err
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "z", *POSITIONS,
                       "--rate", "25", "--rest-anchor", "0")  # fmt: skip
    assert code == 2 and "--rest-anchor must be a time in seconds > 0" in err
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "p", *POSITIONS,
                       "--rate", "25", "--rest-anchor", "1", "--perform", "rollout",
                       "--verify-shape", "none")  # fmt: skip
    assert code == 2 and "rest_anchor=25 models positions relative" in err, err


def test_learn_writes_a_key_motion_split_off_another(tmp_path, capsys, monkeypatch):
    """The sixth vocabulary, seed 11 (tests/test_bouts.py): a key motion split off another is
    listed, saved, reported and recognised like any other. Without the noise floor, as the
    split was found (with it, this seed needs no split)."""
    import json

    from keymotion.tutor import SimulatedTutor, sixth_vocabulary

    tutor = SimulatedTutor(vocabulary=sixth_vocabulary())
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(11))]
    files = []
    for i, X in enumerate(sessions):
        np.save(tmp_path / f"s{i:02d}.npy", X)
        files.append(tmp_path / f"s{i:02d}.npy")
    out = tmp_path / "res"
    monkeypatch.setenv("COLUMNS", "200")  # the table's rows on one line each
    code, stdout, err = run(capsys, "learn", *files, "--out", out, "--method",
                            "keymotion-positions", "--rate", "25", "--seed", "11",
                            "--split-shapes", "0.5", "--noise-floor", "none")  # fmt: skip
    assert code == 0, err
    learner = load_model(out).learner
    assert learner.split_from_, "a key motion is split off another here"
    record = json.loads((out / "keywords.json").read_text())
    rows = {tuple(r["letters"]): r for r in record["keywords"]}
    for child, parent in learner.split_from_.items():
        assert rows[child]["split_from"] == list(parent)
        assert f"{list(child)} split from {list(parent)}" in stdout  # the table of key motions
    assert (out / "report.html").exists()
    code, _, err = run(capsys, "recognize", out, files[0], "--json", tmp_path / "rec.json")
    assert code == 0, err
    found = json.loads((tmp_path / "rec.json").read_text())["sessions"][0]["occurrences"]
    expected = sorted(
        (o.start, o.stop, list(k)) for k, occ in learner.occurrences_.items() for o in occ
        if o.session == 0
    )  # fmt: skip
    assert sorted((o["start"], o["stop"], o["keyword"]) for o in found) == expected


def test_average_exemplar_flag_performs_the_averaged_occurrences(tmp_path, capsys, motif):
    files = _npy_files(tmp_path, motif)
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "a", *POSITIONS,
                       "--average-exemplar")  # fmt: skip
    assert code == 0, err
    learned = load_model(tmp_path / "a").learner
    reference = KeyMotionLearner.from_method(
        "keymotion-positions", n_states=4, n_iter=3, n_init=1, random_state=0,
        average_exemplar=True,
    ).fit(motif)  # fmt: skip
    assert learned.average_exemplar and learned.keywords_ == reference.keywords_
    for kw, motion in reference.motions_.items():
        np.testing.assert_allclose(learned.motions_[kw].trajectory, motion.trajectory)
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "r", *POSITIONS,
                       "--average-exemplar", "--perform", "rollout", "--verify-shape", "none",
                       "--split-shapes", "none")  # fmt: skip
    assert code == 2 and "average_exemplar=True averages" in err, err
    # keymotion-positions averages by default; asked for the rollout, it averages nothing
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "d", *POSITIONS)
    assert code == 0, err
    assert load_model(tmp_path / "d").learner.average_exemplar
    code, _, err = run(capsys, "learn", *files, "--out", tmp_path / "o", *POSITIONS,
                       "--perform", "rollout")  # fmt: skip
    assert code == 0, err
    rolled = load_model(tmp_path / "o").learner
    assert rolled.perform == "rollout" and not rolled.average_exemplar
