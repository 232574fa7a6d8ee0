"""Shared fixtures: small seeded motion data and writers for every input format.

The writers follow the layouts the real tools produce (DeepLabCut's CSV and
pandas/PyTables H5, SLEAP's analysis HDF5, ezc3d's C3D, a plain BVH), so the
readers are tested on files shaped like the ones users have.
"""

from __future__ import annotations

import json
import pickle
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from keymotion.datasets import make_motif_sessions


@pytest.fixture(scope="session")
def motif():
    """Nine sessions of 300 frames of 3-D hand motion (mm, 25 Hz) with planted motions."""
    return make_motif_sessions(n_per_topic=3, n_frames=300, random_state=0).sessions


def write_csv(path, X, names=("x", "y", "z"), rate=None, label=False, delimiter=","):
    """A CSV with a header; a ``t`` column (seconds) if ``rate``; a text ``label`` column."""
    X = np.asarray(X, dtype=np.float64)
    head = (["t"] if rate else []) + list(names) + (["label"] if label else [])
    lines = [delimiter.join(head)]
    for t, row in enumerate(X):
        cells = ([repr(t / rate)] if rate else []) + [
            "" if np.isnan(v) else repr(float(v)) for v in row
        ]
        if label:
            cells.append("rest" if t % 2 else "move")
        lines.append(delimiter.join(cells))
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(path)


def write_c3d(path, points, labels, rate=25.0, units="mm"):
    """A C3D file via ezc3d; ``points`` is (T, n_markers, 3), NaN where occluded."""
    import ezc3d

    points = np.asarray(points, dtype=np.float64)
    T, n, _ = points.shape
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [float(rate)]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["parameters"]["POINT"]["UNITS"]["value"] = [units]
    data = np.ones((4, n, T))
    data[:3] = np.transpose(points, (2, 1, 0))
    c["data"]["points"] = data
    c.write(str(path))
    return str(path)


_BVH = """HIERARCHY
ROOT Hips
{{
  OFFSET 0.0 0.0 0.0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Hand
  {{
    OFFSET 0.0 10.0 0.0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {{
      OFFSET 0.0 5.0 0.0
    }}
  }}
}}
MOTION
Frames: {frames}
Frame Time: {frame_time!r}
{rows}
"""


def write_bvh(path, root_xyz, rotations=None, rate=25.0):
    """A two-joint BVH: root ``Hips`` (position + ZXY rotation) and ``Hand`` (ZXY rotation).

    ``root_xyz`` (T, 3) is the root position; ``rotations`` (T, 6) the Hips
    then Hand Z, X, Y rotations in degrees (zero by default).
    """
    root_xyz = np.asarray(root_xyz, dtype=np.float64)
    T = len(root_xyz)
    rot = np.zeros((T, 6)) if rotations is None else np.asarray(rotations, dtype=np.float64)
    motion = np.hstack([root_xyz, rot[:, :3], rot[:, 3:]])
    rows = "\n".join(" ".join(repr(float(v)) for v in r) for r in motion)
    Path(path).write_text(_BVH.format(frames=T, frame_time=1.0 / rate, rows=rows))
    return str(path)


def write_dlc_csv(path, xy, parts, likelihood=None, scorer="DLC_resnet50_testJan1shuffle1"):
    """DeepLabCut CSV: rows scorer / bodyparts / coords, then index, x, y, likelihood per part.

    ``xy`` is (T, n_parts, 2); ``likelihood`` (T, n_parts), default 0.99.
    """
    xy = np.asarray(xy, dtype=np.float64)
    T, n, _ = xy.shape
    lik = np.full((T, n), 0.99) if likelihood is None else np.asarray(likelihood)
    lines = [
        ",".join(["scorer"] + [scorer] * 3 * n),
        ",".join(["bodyparts"] + [p for p in parts for _ in range(3)]),
        ",".join(["coords"] + ["x", "y", "likelihood"] * n),
    ]
    for t in range(T):
        cells = [str(t)]
        for k in range(n):
            cells += [repr(float(xy[t, k, 0])), repr(float(xy[t, k, 1])), repr(float(lik[t, k]))]
        lines.append(",".join(cells))
    Path(path).write_text("\n".join(lines) + "\n")
    return str(path)


def _dlc_columns(parts, scorer):
    return [(scorer, p, c) for p in parts for c in ("x", "y", "likelihood")]


def _dlc_values(xy, likelihood):
    T, n, _ = xy.shape
    lik = np.full((T, n), 0.99) if likelihood is None else np.asarray(likelihood)
    return np.stack([xy[:, :, 0], xy[:, :, 1], lik], axis=2).reshape(T, 3 * n)


def write_dlc_h5(path, xy, parts, likelihood=None, scorer="DLC_resnet50_testJan1shuffle1"):
    """DeepLabCut H5 as pandas ``to_hdf(format="table")`` lays it out (what DLC writes).

    Group ``df_with_missing`` (attr ``pandas_type = frame_table``) with a
    compound ``table`` (``index``, ``values_block_0``); the column labels are
    a protocol-0 pickle in the table attribute ``values_block_0_kind``, as
    PyTables stores a Python list.
    """
    import h5py

    xy = np.asarray(xy, dtype=np.float64)
    values = _dlc_values(xy, likelihood)
    T, N = values.shape
    with h5py.File(path, "w") as f:
        g = f.create_group("df_with_missing")
        g.attrs["pandas_type"] = np.bytes_(b"frame_table")
        g.attrs["pandas_version"] = np.bytes_(b"0.15.2")
        g.attrs["table_type"] = np.bytes_(b"appendable_frame")
        dt = np.dtype([("index", "<i8"), ("values_block_0", "<f8", (N,))])
        rec = np.zeros(T, dtype=dt)
        rec["index"] = np.arange(T)
        rec["values_block_0"] = values
        table = g.create_dataset("table", data=rec)
        table.attrs["values_block_0_kind"] = np.bytes_(
            pickle.dumps(_dlc_columns(parts, scorer), protocol=0)
        )
    return str(path)


def write_dlc_h5_fixed(path, xy, parts, scorer="DLC_resnet50_testJan1shuffle1"):
    """DeepLabCut H5 in pandas' "fixed" layout (``block0_values`` + MultiIndex levels/codes)."""
    import h5py

    xy = np.asarray(xy, dtype=np.float64)
    values = _dlc_values(xy, None)
    cols = _dlc_columns(parts, scorer)
    with h5py.File(path, "w") as f:
        g = f.create_group("df_with_missing")
        g.attrs["pandas_type"] = np.bytes_(b"frame")
        g.attrs["nblocks"] = 1
        g["block0_values"] = values
        g.attrs["block0_items_nlevels"] = 3
        for k in range(3):
            level = list(dict.fromkeys(c[k] for c in cols))
            g[f"block0_items_level{k}"] = np.array([s.encode() for s in level])
            g[f"block0_items_label{k}"] = np.array([level.index(c[k]) for c in cols], np.int8)
    return str(path)


def write_sleap(path, xy, nodes, tracks=("track_0",)):
    """SLEAP analysis HDF5: ``tracks`` (n_tracks, 2, n_nodes, T), ``node_names``, ``track_names``.

    ``xy`` is (T, n_tracks, n_nodes, 2), NaN where a node was not found.
    """
    import h5py

    xy = np.asarray(xy, dtype=np.float64)
    with h5py.File(path, "w") as f:
        f["tracks"] = np.transpose(xy, (1, 3, 2, 0))
        f["node_names"] = np.array([n.encode() for n in nodes])
        f["track_names"] = np.array([t.encode() for t in tracks])
        f["track_occupancy"] = np.ones((xy.shape[0], xy.shape[1]), dtype=np.uint8)
    return str(path)


@pytest.fixture(scope="session")
def writers():
    """The writers above, for tests that make their own files."""
    return SimpleNamespace(
        csv=write_csv,
        c3d=write_c3d,
        bvh=write_bvh,
        dlc_csv=write_dlc_csv,
        dlc_h5=write_dlc_h5,
        dlc_h5_fixed=write_dlc_h5_fixed,
        sleap=write_sleap,
    )


def _forge_model(folder, edit):
    """Edit a saved model's arrays in place and re-sign model.json: a deliberate forgery.

    ``edit(arrays)`` changes the dict of model.npz's arrays; the checksum in
    model.json is then recomputed, so only the loader's own checks can refuse it.
    """
    from keymotion.io import _sha256

    folder = Path(folder)
    npz = folder / "model.npz"
    with np.load(npz) as z:
        arrays = {k: z[k] for k in z.files}
    edit(arrays)
    np.savez(npz, **arrays)
    meta = json.loads((folder / "model.json").read_text())
    meta["sha256"] = _sha256(npz)
    (folder / "model.json").write_text(json.dumps(meta))


@pytest.fixture(scope="session")
def forge_model():
    """``forge_model(folder, edit)``: change model.npz's arrays and fix the checksum."""
    return _forge_model


def _assert_recognizes_training(learner, sessions):
    """Recognising each training session finds exactly its training occurrences.

    In time order; two keywords with the same span (``bouts``: both parts of one
    movement) may come in either order.
    """
    for k, X in enumerate(sessions):
        found = [(o.start, o.stop, o.keyword) for o in learner.recognize(X)]
        assert [f[:2] for f in found] == sorted(f[:2] for f in found)
        found.sort()
        expected = sorted(
            (o.start, o.stop, o.keyword)
            for occ in learner.occurrences_.values()
            for o in occ
            if o.session == k and _looks_like(learner, X, o)
        )
        assert found == expected


def _looks_like(learner, X, o):
    """With ``verify_shape``: ``o`` within that many spreads of its key motion's exemplar."""
    if getattr(learner, "verify_shape", None) is None:
        return True
    from keymotion.evaluation import dtw_distance

    spread = learner.shape_spreads_[o.keyword]
    if o.stop - o.start <= 2 or np.isnan(spread):
        return True
    shape = np.asarray(learner.motions_[o.keyword].trajectory, dtype=np.float64)
    frames = np.asarray(X[o.start : o.stop], dtype=np.float64)
    d = dtw_distance(shape - shape.mean(axis=0), frames - frames.mean(axis=0))
    return d <= learner.verify_shape * spread


@pytest.fixture(scope="session")
def assert_recognizes_training():
    """``assert_recognizes_training(learner, sessions)``, shared by the pipeline and trim tests."""
    return _assert_recognizes_training
