"""Loaders of the real labelled datasets, checked against the facts in each folder's README.

The data lives in ``../shared/data/<name>`` (or ``$KEYMOTION_DATA``); every test that
needs a dataset skips cleanly when its folder is absent.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import numpy as np
import pytest

from keymotion.errors import InvalidInputError
from keymotion.realdata import (
    DATA_ENV,
    DATASETS,
    data_path,
    load_cmu86,
    load_dataset,
    load_mocap6,
    load_physio_pted,
)

ROOT = (
    Path(os.environ[DATA_ENV])
    if os.environ.get(DATA_ENV)
    else Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
)


def folder(name: str) -> Path:
    path = ROOT / name
    if not path.is_dir():
        pytest.skip(f"{name} data not present at {path}")
    return path


# --------------------------------------------------------------------------- paths


def test_wrong_path_gives_a_clear_error(tmp_path):
    for name in DATASETS:
        with pytest.raises(InvalidInputError, match=f"{name} data not found.*root=") as info:
            load_dataset(name, tmp_path / "nowhere")
        assert "nowhere" in str(info.value)


def test_unknown_dataset_names_the_known_ones():
    with pytest.raises(InvalidInputError, match="known: mocap6, physio-pted, cmu86_4d"):
        data_path("mocap7")


def test_environment_variable_and_parent_folder(monkeypatch, tmp_path):
    path = folder("mocap6")
    monkeypatch.setenv(DATA_ENV, str(path.parent))
    assert data_path("mocap6") == path.resolve()
    monkeypatch.setenv(DATA_ENV, str(tmp_path))
    with pytest.raises(InvalidInputError, match=str(tmp_path)):
        data_path("mocap6")
    # root may be the dataset folder or the folder holding it.
    assert data_path("mocap6", path.parent) == data_path("mocap6", path) == path.resolve()


# --------------------------------------------------------------------------- mocap6


def test_mocap6_shapes_labels_and_rate():
    path = folder("mocap6")
    d = load_mocap6(path)
    assert d.session_names == ("13_29", "13_30", "13_31", "14_06", "14_14", "14_20")
    assert [len(X) for X in d.sessions] == [383, 206, 252, 447, 388, 388]
    assert d.n_frames == 2064
    assert all(X.shape[1] == 12 and X.dtype == np.float64 for X in d.sessions)
    assert d.rate == 10.0
    assert d.channel_names[0] == "root_ty" and d.channel_names[-1] == "lfoot_rx"
    assert d.metadata["subject"] == [13, 13, 13, 14, 14, 14]
    assert d.subset([4]).metadata["subject"] == [14]
    # behaviors.csv: id 1..12 -> name, number of 10 Hz steps (labels here are id - 1).
    with open(path / "behaviors.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    y = np.concatenate(d.labels)
    assert y.min() == 0  # every step is labelled
    for row in rows:
        k = int(row["label"]) - 1
        assert d.label_names[k] == row["name"]
        assert int(np.sum(y == k)) == int(row["n_timesteps"])
        assert sum(k in lab for lab in d.labels) == int(row["n_sequences"])


def test_mocap6_agrees_with_the_per_sequence_csv():
    path = folder("mocap6")
    d = load_mocap6(path, sequences=["13_30"])
    assert d.session_names == ("13_30",)
    with open(path / "10hz" / "13_30.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    X = np.array([[float(r[c]) for c in d.channel_names] for r in rows])
    np.testing.assert_allclose(d.sessions[0], X, atol=1e-5)
    names = [d.label_names[k] for k in d.labels[0]]
    assert names == [r["label_name"] for r in rows]
    # Segments: JumpJack:18 Twist:49 KneeRaise:51 Squat:43 Jog:45 (sequences.csv).
    assert d.spans["JumpJack"] == [(0, 0, 18)]
    assert d.spans["Jog"] == [(0, 161, 206)]
    with pytest.raises(InvalidInputError, match="Unknown mocap6 sequences"):
        load_mocap6(path, sequences=["99_99"])


# --------------------------------------------------------------------------- physio-pted


def test_physio_pted_shapes_rate_and_repetitions():
    path = folder("physio-pted")
    d = load_physio_pted(path)
    assert len(d.sessions) == 40 and d.rate == 25.0
    assert d.session_names[:2] == ("s1_e1", "s1_e2")
    assert all(X.shape[1] == 9 for X in d.sessions)
    assert all(5053 <= len(X) <= 6067 for X in d.sessions)
    assert d.channel_names[:3] == ("acc_x", "acc_y", "acc_z")
    assert d.label_names == ("correct", "too_fast", "low_amplitude")
    assert sum(len(v) for v in d.spans.values()) == 1202
    lengths = np.array([b - a for v in d.spans.values() for _, a, b in v])
    assert 51 <= lengths.min() and lengths.max() <= 262
    assert lengths.mean() == pytest.approx(125, abs=1)
    assert d.metadata["unit"][d.session_names.index("s1_e2")] == 4  # u4 for exercise 2
    assert sorted(set(d.metadata["exercise"])) == list(range(1, 9))


def test_physio_pted_labels_align_with_annotated_repetitions():
    path = folder("physio-pted")
    d = load_physio_pted(path, recordings=["s2_e3", "s1_e2"])
    assert d.session_names == ("s2_e3", "s1_e2")
    with open(path / "annotations.json") as f:
        ann = json.load(f)
    for s, name in enumerate(d.session_names):
        with np.load(path / f"{name}.npz") as raw:
            np.testing.assert_array_equal(d.sessions[s], raw["X"].astype(np.float64))
            occurrence = raw["occurrence"]
        y = d.labels[s]
        assert len(y) == ann[name]["n_samples"]
        for k, cls in enumerate(d.label_names):
            mine = [(a, b) for ss, a, b in d.spans[cls] if ss == s]
            assert mine == [tuple(x) for x in ann[name]["motifs"][cls]]
            for a, b in mine:
                # s1_e2 has repetitions overlapping by 1-2 frames: the later one wins there.
                assert np.mean(y[a:b] == k) > 0.95
        assert np.array_equal(y >= 0, occurrence >= 0)
    # Back-to-back repetitions stay separate spans, as annotated.
    first = sorted(d.spans["correct"])[:2]
    assert first[0][2] <= first[1][1] + 2


# --------------------------------------------------------------------------- cmu86_4d


def test_cmu86_shapes_labels_and_change_points():
    path = folder("cmu86_4d")
    d = load_cmu86(path)
    with open(path / "sequences.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert d.session_names == tuple(r["sequence"] for r in rows)
    assert d.rate == 120.0 and d.n_frames == 65611
    assert d.metadata["labels_shared"] is False
    for X, y, r in zip(d.sessions, d.labels, rows, strict=True):
        assert X.shape == (int(r["T"]), 4)
        change = (np.flatnonzero(np.diff(y)) + 1).tolist()
        assert change == [int(c) for c in r["change_points"].split()]
        order = [int(y[0])] + [int(y[c]) for c in change]
        assert order == [int(c) for c in r["segment_labels_in_order"].split()]
        assert np.unique(y).size == int(r["n_states"])


def test_cmu86_downsampling_block_means_and_majority_labels():
    path = folder("cmu86_4d")
    raw = load_cmu86(path, trials=["86_01"])
    d = load_cmu86(path, trials=["86_01"], downsample=5)
    X, y = raw.sessions[0], raw.labels[0]
    assert d.rate == 24.0
    assert len(d.sessions[0]) == -(-len(X) // 5)  # 4579 frames -> 916 blocks (last partial)
    np.testing.assert_allclose(d.sessions[0][10], X[50:55].mean(axis=0))
    np.testing.assert_allclose(d.sessions[0][-1], X[4575:].mean(axis=0))
    # Change point 588 falls inside block 117 (585..589): 3 of 5 frames are label 0.
    assert d.labels[0][117] == y[587] == 0 and d.labels[0][118] == y[590]
    assert d.metadata["raw_lengths"] == [4579]
    with pytest.raises(InvalidInputError, match="downsample must be an integer >= 1"):
        load_cmu86(path, downsample=0)


def test_subset_renumbers_spans():
    path = folder("mocap6")
    d = load_mocap6(path)
    sub = d.subset([4, 1])
    assert sub.session_names == ("14_14", "13_30")
    assert {s for v in sub.spans.values() for s, _, _ in v} == {0, 1}
    assert (1, 161, 206) in sub.spans["Jog"]
    assert all(s != 1 or (a, b) == (161, 206) for s, a, b in sub.spans["Jog"])
    with pytest.raises(InvalidInputError, match="out of range"):
        d.subset([6])
