"""Readers: every format gives back exactly what was written; missing samples; bad files."""

from __future__ import annotations

import numpy as np
import pytest

from keymotion.errors import InvalidInputError
from keymotion.readers import (
    RawMotion,
    RecordingError,
    available_formats,
    detect_format,
    read_recording,
    read_recordings,
    register_reader,
)


@pytest.fixture()
def X():
    return np.random.default_rng(1).normal(0.0, 10.0, size=(40, 3))


# --------------------------------------------------------------------------- CSV


def test_csv_with_time_column_gives_channels_rate_and_ignores_labels(tmp_path, writers, X):
    path = writers.csv(tmp_path / "a.csv", X, rate=25.0, label=True)
    rec = read_recording(path)
    assert rec.format == "csv"
    assert rec.channels == ("x", "y", "z")
    np.testing.assert_array_equal(rec.X, X)
    assert rec.rate == pytest.approx(25.0)
    assert rec.source == path and rec.first_row == 0 and rec.n_rows == 40
    assert not rec.missing.any


def test_csv_without_time_column_has_no_rate_unless_given(tmp_path, writers, X):
    path = writers.csv(tmp_path / "a.csv", X)
    assert read_recording(path).rate is None
    assert read_recording(path, rate=120.0).rate == 120.0


def test_csv_time_column_counting_frames_gets_a_note(tmp_path, writers, X):
    # A "t" column of 0, 1, 2, ... (e.g. mocap6's 10 Hz steps) reads as 1 Hz: say so.
    path = writers.csv(tmp_path / "a.csv", X, rate=1.0)
    rec = read_recording(path)
    assert rec.rate == 1.0
    assert any("counts 0, 1, 2" in n and "--rate" in n for n in rec.notes)
    rec = read_recording(path, rate=10.0)
    assert rec.rate == 10.0
    # Real seconds, even at 1 Hz from a non-integer start, are left alone.
    for rate in (25.0, 2.0):
        assert not read_recording(writers.csv(tmp_path / "b.csv", X, rate=rate)).notes
    path = tmp_path / "c.csv"
    path.write_text("t,x\n0.5,1\n1.5,2\n2.5,4\n")
    assert read_recording(path).rate == 1.0 and not read_recording(path).notes


def test_a_counter_read_as_a_channel_gets_a_note_unless_chosen(tmp_path):
    # mocap6's CSVs hold start_frame_120hz (0, 12, 24, ...) beside the joint angles.
    path = tmp_path / "m.csv"
    path.write_text(
        "t,start_frame,x,clock\n0,0,1.5,0.04\n1,12,-0.2,0.08\n2,24,0.7,0.12\n3,36,0.1,0.16\n"
    )
    rec = read_recording(path)
    assert rec.channels == ("start_frame", "x", "clock")
    (note,) = [n for n in rec.notes if "counter" in n]
    assert "'start_frame'" in note and "'clock'" in note and "'x'" not in note
    assert "--channels" in note
    chosen = read_recording(path, channels=["start_frame", "x"])
    assert not any("counter" in n for n in chosen.notes)
    # A channel that stays still or wanders is motion, however it starts.
    path.write_text("x,y\n1,0\n1,1\n1,2\n1,4\n")
    assert not any("counter" in n for n in read_recording(path).notes)


def test_csv_frame_and_index_columns_are_not_channels(tmp_path):
    path = tmp_path / "a.csv"
    path.write_text(",frame,x,label_hand\n0,0,1.5,a\n1,1,2.5,b\n2,2,4.0,c\n")
    rec = read_recording(path)
    assert rec.channels == ("x",)
    np.testing.assert_array_equal(rec.X[:, 0], [1.5, 2.5, 4.0])


def test_csv_semicolon_separator_and_channel_choice(tmp_path, writers, X):
    path = writers.csv(tmp_path / "a.csv", X, delimiter=";")
    rec = read_recording(path, channels=["z", "x"])
    assert rec.channels == ("z", "x")
    np.testing.assert_array_equal(rec.X, X[:, [2, 0]])


def test_rate_given_and_rate_in_file_disagree_is_a_note(tmp_path, writers, X):
    path = writers.csv(tmp_path / "a.csv", X, rate=25.0)
    rec = read_recording(path, rate=50.0)
    assert rec.rate == 50.0
    assert any("25 Hz" in n and "50 Hz" in n for n in rec.notes)


# --------------------------------------------------------------------------- NumPy


def test_npy_shapes(tmp_path, X):
    np.save(tmp_path / "a.npy", X)
    rec = read_recording(tmp_path / "a.npy")
    assert rec.channels == ("ch0", "ch1", "ch2") and rec.rate is None
    np.testing.assert_array_equal(rec.X, X)
    np.save(tmp_path / "one.npy", X[:, 0])
    assert read_recording(tmp_path / "one.npy").X.shape == (40, 1)
    kp = X.reshape(40, 1, 3).repeat(2, axis=1) + np.arange(2)[None, :, None]
    np.save(tmp_path / "kp.npy", kp)
    rec = read_recording(tmp_path / "kp.npy")
    assert rec.channels == ("p0_x", "p0_y", "p0_z", "p1_x", "p1_y", "p1_z")
    np.testing.assert_array_equal(rec.X, kp.reshape(40, 6))


def test_npz_data_channels_rate_and_key(tmp_path, X):
    np.savez(tmp_path / "a.npz", X=X, channels=np.array(["a", "b", "c"]), rate=np.array(60.0))
    rec = read_recording(tmp_path / "a.npz")
    assert rec.channels == ("a", "b", "c") and rec.rate == 60.0
    np.testing.assert_array_equal(rec.X, X)
    np.savez(tmp_path / "two.npz", left=X, right=2 * X)
    with pytest.raises(RecordingError, match=r"two\.npz.*left, right.*--key"):
        read_recording(tmp_path / "two.npz")
    np.testing.assert_array_equal(read_recording(tmp_path / "two.npz", key="right").X, 2 * X)
    with pytest.raises(RecordingError, match="has no array 'nope'; its arrays are left, right"):
        read_recording(tmp_path / "two.npz", key="nope")


def test_npz_channel_names_must_fit(tmp_path, X):
    np.savez(tmp_path / "a.npz", X=X, channels=np.array(["a", "b"]))
    with pytest.raises(RecordingError, match="'channels' names 2 channels but 'X' has 3"):
        read_recording(tmp_path / "a.npz")


# --------------------------------------------------------------------------- C3D


def test_c3d_markers_by_name_with_rate_units_and_occlusion(tmp_path, writers, X):
    pts = np.stack([X, X + 100.0], axis=1)  # (T, 2 markers, 3)
    pts[10:13, 1] = np.nan  # the elbow marker is occluded for 3 frames
    path = writers.c3d(tmp_path / "a.c3d", pts, ["hand", "elbow"], rate=100.0)
    rec = read_recording(path, markers=["elbow", "hand"])
    assert rec.format == "c3d"
    assert rec.channels == ("elbow_x", "elbow_y", "elbow_z", "hand_x", "hand_y", "hand_z")
    assert rec.rate == 100.0 and rec.units == "mm"
    # C3D stores float32.
    f32 = pts.astype(np.float32).astype(np.float64)
    np.testing.assert_array_equal(rec.X[:, 3:], f32[:, 0])
    # The gap is interpolated linearly between rows 9 and 13.
    lin = np.linspace(f32[9, 1], f32[13, 1], 5)[1:4]
    np.testing.assert_allclose(rec.X[10:13, :3], lin)
    assert rec.missing.n_missing == 9
    assert {g[1:] for g in rec.missing.gaps} == {(10, 13)}
    with pytest.raises(RecordingError, match="no marker named 'knee'; its markers are hand, elbow"):
        read_recording(path, markers=["knee"])


# --------------------------------------------------------------------------- BVH


def test_bvh_joint_positions_by_forward_kinematics(tmp_path, writers, X):
    rot = np.zeros((len(X), 6))
    rot[:, 0] = 90.0  # Hips Zrotation
    rot[:, 4] = 90.0  # Hand Xrotation
    path = writers.bvh(tmp_path / "a.bvh", X, rot, rate=30.0)
    rec = read_recording(path)
    assert rec.format == "bvh" and rec.rate == pytest.approx(30.0)
    assert rec.channels == ("Hips_x", "Hips_y", "Hips_z", "Hand_x", "Hand_y", "Hand_z")
    np.testing.assert_allclose(rec.X[:, :3], X)
    # Hand = Hips + Rz(90) (0, 10, 0) = Hips + (-10, 0, 0).
    np.testing.assert_allclose(rec.X[:, 3:], X + [-10.0, 0.0, 0.0], atol=1e-9)
    # End site = Hand + Rz(90) Rx(90) (0, 5, 0) = Hand + (0, 0, 5).
    end = read_recording(path, markers=["Hand_End"])
    np.testing.assert_allclose(end.X, X + [-10.0, 0.0, 5.0], atol=1e-9)


def test_bvh_errors(tmp_path, writers, X):
    writers.bvh(tmp_path / "a.bvh", X)
    text = (tmp_path / "a.bvh").read_text()
    (tmp_path / "short.bvh").write_text(text.rsplit("\n", 2)[0] + "\n")
    with pytest.raises(RecordingError, match=r"short\.bvh: the MOTION section has \d+ values"):
        read_recording(tmp_path / "short.bvh")
    (tmp_path / "text.bvh").write_text(text.replace("0.0 0.0 0.0\n", "0.0 zero 0.0\n", 1))
    with pytest.raises(RecordingError, match=r"text\.bvh: bad OFFSET"):
        read_recording(tmp_path / "text.bvh")
    (tmp_path / "not.bvh").write_text("hello")
    with pytest.raises(RecordingError, match="does not start with HIERARCHY"):
        read_recording(tmp_path / "not.bvh")


# --------------------------------------------------------------------------- DeepLabCut, SLEAP


@pytest.fixture()
def xy(X):
    return np.stack([X[:, :2], X[:, 1:]], axis=1)  # (T, 2 parts, 2)


def test_dlc_csv_and_h5_read_the_same_points(tmp_path, writers, xy):
    a = read_recording(writers.dlc_csv(tmp_path / "a.csv", xy, ["nose", "tail"]))
    b = read_recording(writers.dlc_h5(tmp_path / "b.h5", xy, ["nose", "tail"]))
    c = read_recording(writers.dlc_h5_fixed(tmp_path / "c.h5", xy, ["nose", "tail"]))
    for rec in (a, b, c):
        assert rec.format == "deeplabcut" and rec.units == "px"
        assert rec.channels == ("nose_x", "nose_y", "tail_x", "tail_y")
        np.testing.assert_array_equal(rec.X, xy.reshape(len(xy), 4))
    tail = read_recording(tmp_path / "b.h5", markers=["tail"])
    np.testing.assert_array_equal(tail.X, xy[:, 1])


def test_dlc_low_likelihood_points_are_missing_and_interpolated(tmp_path, writers, xy):
    lik = np.full(xy.shape[:2], 0.99)
    lik[5:7, 0] = 0.1
    path = writers.dlc_csv(tmp_path / "a.csv", xy, ["nose", "tail"], likelihood=lik)
    rec = read_recording(path)
    assert any("2 point sample(s) with likelihood < 0.6" in n for n in rec.notes)
    assert rec.missing.n_missing == 4
    expect = np.linspace(xy[4, 0], xy[7, 0], 4)[1:3]
    np.testing.assert_allclose(rec.X[5:7, :2], expect)
    assert rec.interpolated.tolist() == [5 <= t < 7 for t in range(len(xy))]
    kept = read_recording(path, min_likelihood=None)
    np.testing.assert_array_equal(kept.X, xy.reshape(len(xy), 4))


def test_sleap_single_and_multi_track(tmp_path, writers, xy):
    one = xy[:, None]  # (T, 1 track, 2 nodes, 2)
    rec = read_recording(writers.sleap(tmp_path / "a.h5", one, ["head", "thorax"]))
    assert rec.format == "sleap"
    assert rec.channels == ("head_x", "head_y", "thorax_x", "thorax_y")
    np.testing.assert_array_equal(rec.X, xy.reshape(len(xy), 4))
    two = np.stack([xy, xy + 1.0], axis=1)
    path = writers.sleap(tmp_path / "b.h5", two, ["head", "thorax"], tracks=("mouse", "rat"))
    rec = read_recording(path, markers=["rat_head"])
    assert rec.channels == ("rat_head_x", "rat_head_y")
    np.testing.assert_array_equal(rec.X, xy[:, 0] + 1.0)


def test_h5_that_is_neither_dlc_nor_sleap(tmp_path):
    import h5py

    with h5py.File(tmp_path / "x.h5", "w") as f:
        f["something"] = np.zeros(3)
    with pytest.raises(
        RecordingError, match=r"x\.h5: is not a deeplabcut or sleap file.*something"
    ):
        read_recording(tmp_path / "x.h5")


# --------------------------------------------------------------------------- missing samples


def test_missing_samples_interpolated_dropped_and_reported(tmp_path, writers, X):
    Y = X.copy()
    Y[0, 1] = np.nan  # start: frame dropped
    Y[20:23, 0] = np.nan  # interior gap: interpolated
    Y[-2:, 2] = np.nan  # end: frames dropped
    rec = read_recording(writers.csv(tmp_path / "a.csv", Y, rate=25.0))
    assert rec.first_row == 1 and rec.n_frames == 37 and rec.n_rows == 40
    np.testing.assert_allclose(rec.X[19:22, 0], np.linspace(X[19, 0], X[23, 0], 5)[1:4])
    np.testing.assert_array_equal(rec.X[:19], X[1:20])
    m = rec.missing
    assert (m.n_missing, m.dropped_start, m.dropped_end) == (6, 1, 2)
    assert m.gaps == (("x", 20, 23),)  # rows of the file
    assert m.summary() == (
        "6 missing sample(s): 1 gap(s) of up to 3 frame(s) interpolated linearly; "
        "1 frame(s) dropped at the start; 2 frame(s) dropped at the end"
    )
    assert m.as_dict()["gaps"] == [{"channel": "x", "start": 20, "stop": 23}]


def test_gap_longer_than_max_gap_is_an_error(tmp_path, writers, X):
    Y = X.copy()
    Y[10:22, 1] = np.nan
    path = writers.csv(tmp_path / "a.csv", Y)
    with pytest.raises(
        RecordingError, match=r"channel 'y' is missing for 12 frames in a row \(rows 10-21\)"
    ):
        read_recording(path)
    assert read_recording(path, max_gap=12).missing.gaps == (("y", 10, 22),)
    assert read_recording(path, max_gap=None).n_frames == 40


# --------------------------------------------------------------------------- bad files


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", r"is empty; expected a header row"),
        ("x,y\n", r"has a header \(x, y\) but no data rows"),
        ("x,y\n1,2\n3,abc\n", r"line 3, column 'y': 'abc' is not a number"),
        ("x,y\n1,\n2,nan\n3,NA\n", r"channel\(s\) y have no valid sample in all 3 frames"),
        ("1,2\n3,4\n", r"is numbers, not column names; add a header row"),
        ("x,y\n1,2\n3\n", r"line 3 has 1 fields but the header has 2"),
        ("t,label\n0,a\n1,b\n", r"no numeric channel columns among t, label"),
        ("t,x\n0,1\n0.04,2\n0.2,3\n0.24,4\n", r"'t' jumps from 0.04 to 0.2 s at line 4"),
        ("t,x\n0,1\n0,2\n", r"'t' does not increase at line 3"),
        ("x,x\n1,2\n", r"column name\(s\) x appear twice"),
        ("x,y\n1,2\n3,inf\n", r"channel 'y' is infinite at row 1"),
    ],
)
def test_bad_csv_files(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(RecordingError, match=r"bad\.csv: .*" + match):
        read_recording(path)


def test_bad_numpy_files(tmp_path):
    np.save(tmp_path / "4d.npy", np.zeros((3, 4, 5, 6)))
    with pytest.raises(RecordingError, match=r"shape \(3, 4, 5, 6\); expected \(T, D\)"):
        read_recording(tmp_path / "4d.npy")
    np.save(tmp_path / "obj.npy", np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(RecordingError, match=r"obj\.npy: .*no pickle"):
        read_recording(tmp_path / "obj.npy")
    np.savez(tmp_path / "obj.npz", X=np.array([{"a": 1}], dtype=object))
    with pytest.raises(RecordingError, match=r"obj\.npz: .*no pickle"):
        read_recording(tmp_path / "obj.npz")
    np.save(tmp_path / "empty.npy", np.zeros((0, 3)))
    with pytest.raises(RecordingError, match=r"empty\.npy: has no frames"):
        read_recording(tmp_path / "empty.npy")
    np.save(tmp_path / "text.npy", np.array([["a", "b"]]))
    with pytest.raises(RecordingError, match=r"text\.npy: holds an array of dtype <U1"):
        read_recording(tmp_path / "text.npy")
    np.savez(tmp_path / "archive.npz", X=np.zeros((5, 2)))
    (tmp_path / "archive.npz").rename(tmp_path / "renamed.npy")
    with pytest.raises(RecordingError, match=r"renamed\.npy: is an \.npz archive, not an \.npy"):
        read_recording(tmp_path / "renamed.npy")
    (tmp_path / "cut.npz").write_bytes((tmp_path / "renamed.npy").read_bytes()[:100])
    with pytest.raises(RecordingError, match=r"cut\.npz: is not a readable NumPy file"):
        read_recording(tmp_path / "cut.npz")
    (tmp_path / "junk.npy").write_bytes(b"not numpy")
    with pytest.raises(RecordingError, match=r"junk\.npy: "):
        read_recording(tmp_path / "junk.npy")


def test_unknown_suffix_missing_file_and_unknown_format(tmp_path):
    (tmp_path / "a.xyz").write_text("1")
    with pytest.raises(RecordingError, match=r"a\.xyz: unknown file type '\.xyz'.*--format NAME"):
        read_recording(tmp_path / "a.xyz")
    with pytest.raises(RecordingError, match=r"nope\.csv: no such file"):
        read_recording(tmp_path / "nope.csv")
    with pytest.raises(InvalidInputError, match="unknown format 'tsv2'; choose one of"):
        read_recording(tmp_path / "a.xyz", format="tsv2")


def test_markers_on_a_format_without_points_is_an_error(tmp_path, writers, X):
    path = writers.csv(tmp_path / "a.csv", X)
    with pytest.raises(InvalidInputError, match=r"a\.csv: csv files have no markers.*--channels"):
        read_recording(path, markers=["x"])


def test_recordings_must_share_channels_and_rate(tmp_path, writers, X):
    a = writers.csv(tmp_path / "a.csv", X, rate=25.0)
    b = writers.csv(tmp_path / "b.csv", X, names=("x", "y", "w"), rate=25.0)
    c = writers.csv(tmp_path / "c.csv", X, rate=50.0)
    with pytest.raises(RecordingError, match=r"missing \['z'\], extra \['w'\].*--channels"):
        read_recordings([a, b])
    with pytest.raises(RecordingError, match="sampled at 50 Hz but .* at 25 Hz"):
        read_recordings([a, c])
    assert len(read_recordings([a, c], rate=25.0)) == 2


# --------------------------------------------------------------------------- registry


def test_register_a_new_format(tmp_path):
    def read_pairs(path, options):
        rows = [line.split() for line in path.read_text().splitlines()]
        return RawMotion(np.array(rows, dtype=float), ("a", "b"), rate=10.0, units="cm")

    register_reader("pairs-test", read_pairs, extensions=(".pairs",), description="test")
    try:
        (tmp_path / "x.pairs").write_text("1 2\n3 4\n5 6\n")
        assert detect_format(tmp_path / "x.pairs") == "pairs-test"
        rec = read_recording(tmp_path / "x.pairs")
        assert rec.channels == ("a", "b") and rec.rate == 10.0 and rec.units == "cm"
        np.testing.assert_array_equal(rec.X, [[1, 2], [3, 4], [5, 6]])
        assert "pairs-test" in {s.name for s in available_formats()}
        with pytest.raises(InvalidInputError, match="already registered; pass replace=True"):
            register_reader("pairs-test", read_pairs, extensions=(".pairs",))
    finally:
        from keymotion import readers

        readers._READERS.pop("pairs-test", None)


def test_every_documented_format_is_registered():
    names = {s.name for s in available_formats()}
    assert {"csv", "npy", "npz", "c3d", "bvh", "deeplabcut", "sleap"} <= names
