"""Benchmark harness: smoke run, reproducibility, rendering, scoring glue and the command."""

from __future__ import annotations

import json
import re
import sys

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from keymotion.errors import InvalidInputError
from keymotion.evaluate import (  # _score_*: the scoring glue, tested directly
    Benchmark,
    BenchmarkResult,
    MotifOutput,
    MotifUnit,
    Row,
    SegmentUnit,
    _score_motif,
    _score_segment,
    evaluate,
    run_benchmarks,
    to_json,
    to_markdown,
    tutor_dataset,
)
from keymotion.evaluation import dtw_distance

MEAN_SD = re.compile(r"\d+\.\d+ ± \d+\.\d+")


@pytest.fixture(scope="module")
def quick():
    """A tiny benchmark: the quick tutor (6 sessions), two methods, two seeds."""
    return run_benchmarks(
        ["tutor"], ["keymotion", "kmeans"], [0, 1], noise_levels=[1.0], quick=True
    )


def test_quick_run_gives_markdown_and_json_with_mean_sd_rows(quick):
    keys = [b.key for b in quick.benchmarks]
    assert keys == ["tutor-segment-1", "tutor-motif-1"]
    md = to_markdown(quick)
    assert md.count("\n## ") + md.startswith("## ") == 2
    table_rows = [line for line in md.splitlines() if line.startswith("| ") and "±" in line]
    # segment task: keymotion + k-means; motif task: keymotion only (k-means has no motif task).
    assert len(table_rows) == 3
    assert all(len(MEAN_SD.findall(line)) >= 6 for line in table_rows)
    assert "**keymotion SARM, paper settings" in md
    assert "seeds 0–1 (2 seeds" in md
    data = json.loads(json.dumps(to_json(quick)))
    assert data["seeds"] == [0, 1]
    rows = {(r["benchmark"], r["method"]): r for r in data["rows"]}
    seg = rows[("tutor-segment-1", "kmeans")]
    assert seg["status"] == "ok" and len(seg["per_seed"]["hamming"]) == 2
    assert seg["mean"]["hamming"] == pytest.approx(np.mean(seg["per_seed"]["hamming"]))
    assert seg["sd"]["hamming"] == pytest.approx(np.std(seg["per_seed"]["hamming"], ddof=1))
    assert all(0.0 <= h <= 1.0 for h in seg["per_seed"]["hamming"])
    assert len(seg["wall_s"]) == 2


def test_same_seed_same_numbers(quick):
    again = run_benchmarks(["tutor"], ["keymotion", "kmeans"], [0], noise_levels=[1.0], quick=True)
    first = {(r.benchmark, r.method): r.values for r in quick.rows}
    for r in again.rows:
        for metric, values in r.values.items():
            np.testing.assert_array_equal(values, first[(r.benchmark, r.method)][metric][:1])


def test_missing_data_is_skipped_with_a_note_or_raises(tmp_path):
    res = run_benchmarks(["mocap6"], ["kmeans"], [0], data_root=tmp_path)
    assert res.benchmarks == [] and res.rows == []
    assert "not found" in res.notes["mocap6"][0]
    assert "skipped" in to_markdown(res)
    with pytest.raises(InvalidInputError, match="mocap6 data not found"):
        run_benchmarks(["mocap6"], ["kmeans"], [0], data_root=tmp_path, skip_missing_data=False)


def test_unknown_names_and_no_seeds_are_refused():
    with pytest.raises(InvalidInputError, match="Unknown dataset.*choose from mocap6"):
        run_benchmarks(["mocap7"], seeds=[0])
    with pytest.raises(InvalidInputError, match=r"Unknown method.*'kmeans'"):
        run_benchmarks(["tutor"], ["kmeens"], [0])
    with pytest.raises(InvalidInputError, match="seeds is empty"):
        run_benchmarks(["tutor"], seeds=[])


def test_missing_baseline_library_gives_a_skipped_row(monkeypatch):
    monkeypatch.setitem(sys.modules, "sklearn.cluster", None)
    res = run_benchmarks(["tutor"], ["kmeans"], [0], noise_levels=[1.0], quick=True)
    (row,) = res.rows
    assert row.status == "skipped" and "keymotion[baselines]" in row.message
    assert "skipped: segment_kmeans needs scikit-learn" in to_markdown(res)


def _row(bench, method, hamming, paper=False):
    r = Row(bench, method, method, "n_states", paper, [0, 1])
    r.values = {"hamming": hamming, "ari": [0.5, 0.5], "nmi": [0.5, 0.5]}
    r.wall_s = [1.0, 1.0]
    return r


def test_table_says_where_the_paper_settings_lose():
    bench = Benchmark("toy", "toy data", "segment", "protocol text", lambda seed: [])
    rows = [
        _row("toy", "keymotion", [0.4, 0.5], paper=True),
        _row("toy", "keymotion-60", [0.1, 0.1]),  # ours: never a "baseline that wins"
        _row("toy", "kmeans", [0.3, 0.3]),
        _row("toy", "gaussian_hmm", [0.6, 0.6]),
    ]
    res = BenchmarkResult([bench], rows, [0, 1], {}, {}, {}, 0.0)
    md = to_markdown(res)
    (verdict,) = [line for line in md.splitlines() if line.startswith("- ")]
    assert "loses to a baseline" in verdict
    assert "norm. Hamming (0.450 against kmeans 0.300)" in verdict
    assert "gaussian_hmm" not in verdict and "keymotion-60" not in verdict
    assert "| kmeans † |" in md and "| **keymotion** |" in md
    assert "0.450 ± 0.071" in md  # mean ± sample sd of 0.4, 0.5


def _script(name: str):
    """A benchmark script of this checkout, imported as a module (skipped where it is absent)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / f"{name}.py"
    if not path.exists():
        pytest.skip(f"benchmarks/{name}.py is not in this checkout")
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _bench_script():
    return _script("bench_evaluate")


def test_bench_commands_list_each_command_once_at_its_last_run():
    commands = _bench_script()._commands
    assert commands("full", "merge a") == "full\nmerge a"
    assert commands("full\nmerge a\nmerge b", "merge a") == "full\nmerge b\nmerge a"


def test_bench_merge_replaces_only_the_rows_rerun():
    merge = _bench_script().merge
    env = {"date": "2026-01-01", "machine": "m"}
    a = Benchmark("a", "first", "segment", "protocol a", lambda seed: [], tolerance=3)
    b = Benchmark("b", "second", "segment", "protocol b", lambda seed: [])
    old_rows = [_row("a", "keymotion", [0.4, 0.5], paper=True), _row("a", "kmeans", [0.3, 0.3]),
                _row("b", "keymotion", [0.2, 0.2], paper=True),
                _row("b", "keymotion-renamed", [0.1, 0.1])]  # fmt: skip
    old = to_json(BenchmarkResult([a, b], old_rows, [0, 1], {"a": ["note a"]}, {}, env, 60.0))
    old = json.loads(json.dumps(old))  # as read back from the file
    new_rows = [_row("a", "kmeans", [0.9, 0.8]), _row("a", "keymotion-60", [0.1, 0.2])]
    new = BenchmarkResult([a], new_rows, [0, 1], {}, {}, {"date": "2026-02-02"}, 6.0)
    merged = merge(new, old)
    assert [b.key for b in merged.benchmarks] == ["a", "b"]
    got = {(r.benchmark, r.method): r.values["hamming"] for r in merged.rows}
    # the row of a method no longer in METHODS is dropped, not kept under its old name
    assert got == {("a", "keymotion"): [0.4, 0.5], ("a", "kmeans"): [0.9, 0.8],
                   ("a", "keymotion-60"): [0.1, 0.2], ("b", "keymotion"): [0.2, 0.2]}  # fmt: skip
    # table order: the paper's row, then keymotion-60, then kmeans (METHODS order)
    assert [r.method for r in merged.rows if r.benchmark == "a"] == [
        "keymotion", "keymotion-60", "kmeans"]  # fmt: skip
    assert merged.benchmarks[1].protocol == "protocol b" and merged.total_s == 66.0
    assert merged.environment["date"] == "2026-01-01 (rows merged on 2026-02-02)"
    again = merge(BenchmarkResult([], [], [0, 1], {}, {}, {"date": "2026-03-03"}, 0.0),
                  json.loads(json.dumps(to_json(merged))))  # fmt: skip
    assert again.environment["date"] == "2026-01-01 (rows merged on 2026-02-02, 2026-03-03)"
    # a merge records the threads its rows ran with, and a later merge keeps the note
    threads = {"date": "2026-04-04", "threads": "1 numba threads and OMP_WAIT_POLICY=PASSIVE"}
    third = merge(BenchmarkResult([], [], [0, 1], {}, {}, threads, 0.0),
                  json.loads(json.dumps(to_json(again))))  # fmt: skip
    fourth = merge(BenchmarkResult([], [], [0, 1], {}, {}, {"date": "2026-05-05"}, 0.0),
                   json.loads(json.dumps(to_json(third))))  # fmt: skip
    assert fourth.environment["date"] == (
        "2026-01-01 (rows merged on 2026-02-02, 2026-03-03, 2026-04-04 with 1 numba threads "
        "and OMP_WAIT_POLICY=PASSIVE, 2026-05-05)"
    )
    assert len(again.rows) == len(merged.rows)
    md = to_markdown(merged)
    assert "| kmeans |" in md and "0.850 ± 0.071" in md and "protocol b" in md
    with pytest.raises(SystemExit, match="seeds"):
        merge(BenchmarkResult([a], new_rows, [0, 1, 2], {}, {}, env, 1.0), old)


def test_keymotion_rows_decode_with_a_minimum_run_of_half_a_second_and_argmax_rows_do_not():
    from keymotion.datasets import make_switching_ar
    from keymotion.evaluate import METHODS

    rows = {(m.task, m.key): m for m in METHODS}
    data = make_switching_ar(n_sessions=2, n_frames=200, n_regimes=2, random_state=3)
    shortest = {}
    for rate, frames in ((10.0, 5), (25.0, 12)):
        unit = SegmentUnit("u", data.sessions, data.states, 2, [1, 1], rate=rate)
        for key in ("keymotion-learned", "keymotion-learned-argmax"):
            runs = []
            for path in rows[("segment", key)].run(unit, 0):
                change = np.flatnonzero(np.diff(path)) + 1
                runs += np.diff(change).tolist()  # runs cut by neither end of the recording
            shortest[key, rate] = min(runs, default=frames)
        assert shortest["keymotion-learned", rate] >= frames
    assert min(shortest["keymotion-learned-argmax", r] for r in (10.0, 25.0)) < 5
    d = tutor_dataset(0, n_per_topic=1)
    unit = MotifUnit("m", d.sessions, d.spans, [[0, 1, 2]], rate=float(d.rate))
    out = rows[("motif", "keymotion-mdl")].run(unit, 0)
    for spans in out.spans.values():  # an occurrence holds at least one 12-frame run
        assert all(b - a >= 12 for _, a, b in spans)


def test_person_row_with_one_person_is_the_shared_model_with_its_restarts():
    from keymotion.datasets import make_switching_ar
    from keymotion.evaluate import METHODS, PERSON_RESTARTS, _keymotion_method_segment

    row = {(m.task, m.key): m for m in METHODS}[("segment", "keymotion-learned-person")]
    data = make_switching_ar(n_sessions=4, n_frames=150, n_regimes=2, random_state=5)
    one = SegmentUnit("u", data.sessions, data.states, 2, [1] * 4, rate=10.0)
    # One person: each version is the state itself, so the row is the shared
    # method with the same restarts.
    shared = _keymotion_method_segment(one, 0, n_init=PERSON_RESTARTS)
    for a, b in zip(row.run(one, 0), shared, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    ("key", "anneal"),
    [("keymotion-learned-person", None), ("keymotion-learned-person-annealed", 0.1)],
)
def test_person_row_fits_one_version_per_person_and_reads_each_session_with_it(
    monkeypatch, key, anneal
):
    from keymotion.datasets import make_switching_ar
    from keymotion.evaluate import ADAPT_PRIOR, ANNEAL, METHODS, PERSON_RESTARTS
    from keymotion.sarm import SARM

    assert anneal is None or anneal == ANNEAL

    fitted: list[SARM] = []
    fit = SARM.fit

    def spy(self, sessions, groups=None):
        fitted.append(fit(self, sessions, groups=groups))
        return fitted[-1]

    monkeypatch.setattr(SARM, "fit", spy)
    row = {(m.task, m.key): m for m in METHODS}[("segment", key)]
    data = make_switching_ar(n_sessions=4, n_frames=150, n_regimes=2, random_state=5)
    people = ["ann", "ann", "bob", "bob"]
    unit = SegmentUnit("u", data.sessions, data.states, 2, [1] * 4, rate=10.0, people=people)
    paths = row.run(unit, 0)
    (model,) = fitted
    assert (model.adapt_prior, model.n_init, model.anneal) == (ADAPT_PRIOR, PERSON_RESTARTS, anneal)
    assert model.session_groups_ == tuple(people)
    for X, person, path in zip(data.sessions, people, paths, strict=True):
        own = SARM.from_params(model.group_params_[person])
        np.testing.assert_array_equal(path, own.decode(X, "viterbi", 5))  # 0.5 s at 10 Hz


def test_segment_scoring_drops_first_frame_and_uses_tolerance():
    labels = [np.array([0] * 10 + [1] * 10)]
    unit = SegmentUnit("u", [np.zeros((20, 1))], labels, 2, [1])
    pred = [np.array([5] + [0] * 11 + [1] * 8)]  # first frame wrong (dropped), boundary 2 late
    s = _score_segment(unit, pred, tolerance=2)
    assert s["hamming"] == pytest.approx(2 / 19)
    assert (s["boundary_f1"], s["n_states_used"]) == (1.0, 2.0)
    assert _score_segment(unit, pred, tolerance=1)["boundary_f1"] == 0.0


def test_motif_scoring_per_series_and_dtw():
    ramp = np.linspace(0.0, 1.0, 10)[:, None]
    X = np.zeros((40, 1))
    X[5:15] = ramp
    X[25:35] = ramp
    unit = MotifUnit(
        "u",
        [X, X.copy()],
        {"ramp": [(0, 5, 15), (0, 25, 35), (1, 5, 15)]},
        series=[[0], [1]],
        dtw=True,
    )
    out = MotifOutput({"k": [(0, 5, 15), (1, 25, 35)]}, {"k": ramp + 1.0}, [(1, 2), (1, 2, 3)])
    first, second = _score_motif(unit, out)
    # Series 0: one occurrence, a hit; 1 of 2 repetitions found.
    assert (first["precision"], first["recall"]) == (1.0, 0.5)
    # DTW of the generated motion to the repetitions of its class in that series only.
    want = np.mean([dtw_distance(ramp + 1.0, X[5:15]), dtw_distance(ramp + 1.0, X[25:35])])
    assert first["dtw"] == pytest.approx(want) and want > 0.1
    assert first["substring_share"] == 0.5
    # Series 1: the occurrence misses the only repetition.
    assert (second["f1"], second["n_motifs"]) == (0.0, 1.0)


def test_evaluate_command_registered_with_typer(tmp_path):
    app = typer.Typer()
    app.command()(evaluate)

    @app.callback()
    def _main() -> None:
        """Like keymotion's app: several commands, so the name is needed."""

    args = ["evaluate", "--quick", "--dataset", "tutor", "--method", "kmeans", "--seeds", "2"]
    args += ["--noise", "1", "--out", str(tmp_path), "--quiet"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "k-means on frames" in result.output
    md = (tmp_path / "evaluation.md").read_text()
    assert MEAN_SD.search(md)
    data = json.loads((tmp_path / "evaluation.json").read_text())
    assert data["seeds"] == [0, 1]
    bad = CliRunner().invoke(app, ["evaluate", "--dataset", "nowhere"])
    assert isinstance(bad.exception, InvalidInputError)


def _two_people():
    from keymotion.realdata import LabelledDataset

    rng = np.random.default_rng(0)
    labels = [np.repeat([0, 1], 30) for _ in range(4)]
    # person 13 moves channel 0 three times as much as person 14 in behaviour 0
    sessions = [
        np.c_[
            rng.normal(size=60) * np.where(y == 0, 3.0 if i < 2 else 1.0, 1.0), rng.normal(size=60)
        ]
        for i, y in enumerate(labels)
    ]
    return LabelledDataset(
        name="two-people",
        sessions=sessions,
        labels=labels,
        label_names=("a", "b"),
        rate=10.0,
        channel_names=("x", "y"),
        session_names=("13_01", "13_02", "14_01", "14_02"),
        spans={},
    )


def test_noise_diagnosis_counts_every_frame_once(capsys, monkeypatch):
    import sys
    from pathlib import Path

    demo = _script("bench_demo")
    monkeypatch.setitem(sys.modules, "bench_demo", demo)  # diagnose_noise imports its sibling
    monkeypatch.syspath_prepend(str(Path(demo.__file__).parent))
    diag = _script("diagnose_noise")
    assert diag.spelling(np.array([3, 3, 0, 0, 0, 3, 1])) == (3, 0, 3, 1)
    assert diag.spelling(np.array([2])) == (2,)
    assert diag.main(["--vocabulary", "paper", "--noise-mm", "1", "--seed", "0"]) == 0
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.startswith("| ") and "---" not in line]
    header, states = rows[0], rows[1:]
    names = [c.strip() for c in header.split("|")[2:-5]]
    assert len(states) == 10  # one row per state
    counts = np.array([[int(c) for c in row.split("|")[2 : 2 + len(names) + 1]] for row in states])
    # every modelled frame of the 21 sessions falls in exactly one cell
    from keymotion.tutor import SimulatedTutor

    tutor = SimulatedTutor()
    recordings = tutor.record_sessions(np.random.default_rng(0), n_per_topic=7, duration_s=20.0)
    assert counts.sum() == sum(len(r.X) for r in recordings)
    assert counts[:, -1].sum() == sum(int((np.asarray(r.labels) < 0).sum()) for r in recordings)
    for name in tutor.vocabulary.meaningful_names:
        assert f"- {name}: " in out
    assert "- key motions: " in out


def test_mocap6_diagnosis_finds_a_behaviour_split_by_person():
    diag = _script("diagnose_mocap6")
    data = _two_people()
    assert diag.subjects(data) == ["13", "13", "14", "14"]
    assert diag.session_groups(data, "person") == ["13", "13", "14", "14"]
    assert diag.session_groups(data, "recording") == ["13_01", "13_02", "14_01", "14_02"]
    # behaviour "a": state 0 in person 13's sequences, state 2 in person 14's; "b": state 1
    states = [np.where(y == 0, 0 if i < 2 else 2, 1) for i, y in enumerate(data.labels)]
    assert diag.split_by_person(data, states) == ["a"]
    assert diag.split_by_person(data, [np.where(y == 0, 0, 1) for y in data.labels]) == []
    # a person with too few frames of a behaviour does not count
    assert diag.split_by_person(data, states, min_frames=100) == []
    table = diag.spread_table(data, "a", n_channels=1)
    assert table.splitlines()[2].startswith("| x |")  # the channel that differs most
    ratio = float(table.splitlines()[2].split("|")[-2])
    assert 2.0 < ratio < 4.5  # about 3, sampled


def test_mocap6_diagnosis_reports_the_likelihood_choice_of_the_first_k_restarts(tmp_path):
    diag = _script("diagnose_mocap6")
    data = _two_people()
    # 12 restarts per seed, each more likely than the one before: the first k keep restart k - 1
    rows = [
        dict(seed=s, restart=i, loglik=float(i), hamming=0.1 + 0.01 * i, split=["a"] * (i % 2))
        for s in (0, 1)
        for i in range(12)
    ]
    text = diag.summarise(data, rows, n_init=12)
    assert (
        "| highest log-likelihood of the first 3 (the method, ``n_init=3``) | 0.120 ± 0.000 |"
        in text
    )
    assert "| of the first 10 | 0.190 ± 0.000 |" in text
    assert "| highest log-likelihood of all 12 | 0.210 ± 0.000 |" in text
    assert "of the first 20" not in text  # more than were run
    assert "| the best (oracle: reads the labels) | 0.100 ± 0.000 |" in text
    diag.likelihood_figure(rows, tmp_path / "restarts.png", "two seeds")
    assert (tmp_path / "restarts.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_two_people_benchmark_shifts_only_the_second_persons_regimes():
    bench = _script("bench_anneal")

    def regime_means(shift):
        sessions, states, people = bench.two_people(np.random.default_rng(0), shift, 0.0)
        assert people == [0, 0, 0, 1, 1, 1] and len(sessions) == 6
        assert all(X.shape == (bench.FRAMES, bench.N_CHANNELS) for X in sessions)
        assert {int(j) for z in states for j in z} == set(range(bench.N_REGIMES))
        X, z = np.vstack(sessions), np.concatenate(states)
        who = np.repeat(people, bench.FRAMES)
        return np.array([[X[(z == j) & (who == p)].mean(0) for j in range(6)] for p in (0, 1)])

    # with no shift the people's regimes differ only by transients and noise
    same = np.abs(np.subtract(*regime_means(0.0))).mean()
    moved = np.abs(np.subtract(*regime_means(6.0))).mean()
    assert moved > 3 * same


def test_demo_summary_table_is_the_one_in_the_docs():
    """docs/demo.md's summary table is demo_summary.py's copy of the committed JSON files."""
    from pathlib import Path

    summary = _script("demo_summary")
    docs = Path(__file__).resolve().parents[1] / "docs"
    if not all((docs / f"demo_{v}.json").exists() for v in summary.VOCABULARIES):
        pytest.skip("the bench_demo JSON files are not in this checkout")
    table = summary.table(docs)
    assert table.startswith(summary.HEADER)
    assert table in (docs / "demo.md").read_text(), (
        "docs/demo.md's summary table is stale: run python benchmarks/demo_summary.py "
        "--write docs/demo.md"
    )


def test_tables_change_compares_every_keymotion_row_seed_set(tmp_path, capsys, monkeypatch):
    """benchmarks/tables_change.py: F1, exact and both-kept, before -> after, and the totals."""
    import json
    from pathlib import Path

    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    change = _script("tables_change")

    def runs(f1s, exact, both):
        return [
            dict(seed=i, motif_f1=f, exact=e, all_motions_kept=b)
            for i, (f, e, b) in enumerate(zip(f1s, exact, both, strict=True))
        ]

    rows = {  # setting -> (before, after) as (F1 per seed, exact, both)
        "paper": (([0.1, 0.2], [0, 0], [0, 0]), ([0.9, 0.9], [1, 1], [1, 1])),  # not compared
        "keymotion, up": (([0.8, 0.9], [1, 0], [1, 1]), ([0.9, 1.0], [1, 1], [1, 1])),
        "keymotion, level": (([0.5, 0.5], [1, 1], [0, 1]), ([0.502, 0.5], [1, 1], [0, 1])),
        "keymotion, down": (([0.9, 0.9], [1, 1], [1, 1]), ([0.7, 0.9], [0, 1], [1, 0])),
        "keymotion, only after": (None, ([1.0, 1.0], [1, 1], [1, 1])),
    }
    for side, folder in enumerate(("old", "new")):
        (tmp_path / folder).mkdir()
        for v in ("paper", "sixth"):
            data = [
                dict(setting=name, runs=runs(*pair[side]))
                for name, pair in rows.items()
                if pair[side] is not None
            ]
            (tmp_path / folder / f"demo_{v}.json").write_text(json.dumps(data))
    argv = [str(tmp_path / "old"), "--new", str(tmp_path / "new"), "--vocabulary", "paper", "sixth"]
    assert change.main(argv) == 0
    out = capsys.readouterr().out
    lines = {line.split(" | ")[0].lstrip("| "): line for line in out.splitlines()}
    assert "paper" not in lines and "keymotion, only after" not in lines
    assert lines["keymotion, up"].count("0.85 → 0.95; 1 → 2; 2") == 2
    assert lines["keymotion, down"].count("0.90 → 0.80; 2 → 1; 2 → 1") == 2
    assert "cells: 2 higher, 2 lower, 2 level (within 0.005); of 12 runs" in out
    assert "the filter exact in 10 → 10, both motions kept in 10 → 8" in out
    # a vocabulary one side has no tables of (written after the old commit) is left out, and
    # said so; asked for by name, it is an error
    (tmp_path / "old" / "demo_sixth.json").unlink()
    assert change.main([str(tmp_path / "old"), "--new", str(tmp_path / "new")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("(left out: alternative, held-out, fourth, fifth, sixth, seventh,")
    assert "| row | paper |\n" in out and "of 6 runs" in out
    with pytest.raises(SystemExit):
        change.main([*argv[:3], "--vocabulary", "sixth"])


def test_persons_table_counts_both_kept_and_exact_per_person(tmp_path, capsys, monkeypatch):
    """benchmarks/persons_table.py: per person and row, both kept; exact before -> default."""
    import json
    from pathlib import Path

    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    table = _script("persons_table")
    main_row, before = table.MAIN, next(k for k in table.SETTINGS if table.BEFORE["both"] in k)
    floorless = next(k for k in table.SETTINGS if table.BEFORE["noise-floor"] in k)

    def runs(exact, both):
        return [
            dict(seed=i, motif_f1=1.0, exact=e, all_motions_kept=b)
            for i, (e, b) in enumerate(zip(exact, both, strict=True))
        ]

    for person, k in (("a", 0), ("b", 1)):
        (tmp_path / person).mkdir()
        for v in table.FIRST_SIX:
            rows = [  # the sixth: none kept before; the default keeps both in A's 2 runs, B's 1
                dict(setting=before, runs=runs([1, 1], [0, 0] if v == "sixth" else [1, 1])),
                dict(setting=floorless, runs=runs([1, 0], [1, 0])),
                dict(setting=main_row, runs=runs([1, k], [1, 1 - k])),
            ]
            (tmp_path / person / f"demo_{v}.json").write_text(json.dumps(rows))
    argv = [f"A={tmp_path / 'a'}", f"B={tmp_path / 'b'}", "--rows", "noise-floor"]
    assert table.main(argv) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("| person | both kept: before | without noise-floor | the default |")
    assert out[2] == "| A | 10/12 | 6 | 12 | 12 → 6 | 0 → 2 of 2 |"
    assert out[3] == "| B | 10/12 | 6 | 6 | 12 → 12 | 0 → 1 of 2 |"
    assert out[4] == "| all | 20/24 | 12/24 | 18/24 | 24 → 18 | |"
    with pytest.raises(SystemExit):
        table.main([str(tmp_path / "a")])  # no NAME=


def test_persons_table_f1_pairs_the_runs_seed_by_seed(tmp_path, capsys, monkeypatch):
    """persons_table.py --f1: mean F1 before -> default, and the runs that moved by > 0.02."""
    import json
    from pathlib import Path

    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    table = _script("persons_table")
    before = table.setting_before("average")

    def runs(f1, exact):
        return [dict(seed=i, motif_f1=f, exact=e, all_motions_kept=e) for i, (f, e) in
                enumerate(zip(f1, exact, strict=True))]  # fmt: skip

    (tmp_path / "a").mkdir()
    for v, old, new in (("paper", [0.9, 0.5], [1.0, 0.49]), ("sixth", [0.8, 0.8], [0.7, 0.81])):
        rows = [dict(setting=before, runs=runs(old, [1, 0])),
                dict(setting=table.MAIN, runs=runs(new, [1, 1]))]  # fmt: skip
        (tmp_path / "a" / f"demo_{v}.json").write_text(json.dumps(rows))
    argv = ["--f1", "--before", "average", f"A={tmp_path / 'a'}", "--vocabulary", "paper", "sixth"]
    assert table.main(argv) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "| person | paper | sixth | exact | both kept |"
    assert out[2] == "| A | 0.700 → 0.745 | 0.800 → 0.755 | 2 → 4 of 4 | 2 → 4 |"
    # seed 0 of paper rose by 0.1, seed 0 of sixth fell by 0.1; the others moved by 0.01
    assert out[3] == (
        "| all | F1 higher by more than 0.02 in 1 runs, lower in 1 |  | 2 → 4 of 4 | 2 → 4 |"
    )


def test_practice_benchmark_judges_each_key_motion_with_and_without_practice(
    capsys, monkeypatch, tmp_path
):
    from pathlib import Path

    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "benchmarks"))
    bench = _script("bench_practice")
    row = bench.run_seed("paper", 0, ["paper"], [0, 1], "auto", gains=[1.0, 1.5])
    assert set(row["matched"].values()) == {"up-down", "square"}
    cells = [(1.0, 0), (1.0, 1), (1.5, 1)]
    for cell in cells:
        assert set(row["judged"]["paper"][cell]) == set(row["executed"]["paper"][cell])
    # with no update the gain does nothing: the command is the trajectory itself
    for kw, path in row["executed"]["paper"][1.0, 0].items():
        np.testing.assert_array_equal(path, row["executed"]["paper"][1.5, 0][kw])
    lines = bench.report([row], "paper", ["paper"], cells)
    right = [
        sum(row["judged"]["paper"][c][k] == m for k, m in row["matched"].items()) for c in cells
    ]
    assert lines[0].startswith(f"| paper | paper | {right[0]}/2 | {right[1]}/2 | {right[2]}/2 | ")


@pytest.fixture
def fitted_sarms(monkeypatch):
    """Every ``(SARM, groups)`` that ``SARM.fit`` fits while the test runs, in order."""
    from keymotion.sarm import SARM

    fitted: list[tuple[SARM, object]] = []
    fit = SARM.fit

    def spy(self, sessions, groups=None):
        fitted.append((fit(self, sessions, groups=groups), groups))
        return fitted[-1][0]

    monkeypatch.setattr(SARM, "fit", spy)
    return fitted


def test_recording_annealed_row_fits_every_recording_its_own_version_told_nothing(fitted_sarms):
    from keymotion.datasets import make_switching_ar
    from keymotion.evaluate import ADAPT_PRIOR, ANNEAL, METHODS, PERSON_RESTARTS
    from keymotion.sarm import SARM

    fitted = fitted_sarms
    row = {(m.task, m.key): m for m in METHODS}[("segment", "keymotion-learned-adapted-annealed")]
    data = make_switching_ar(n_sessions=3, n_frames=150, n_regimes=2, random_state=5)
    # The people are known here, but the row must not use them.
    unit = SegmentUnit("u", data.sessions, data.states, 2, [1] * 3, rate=10.0, people=[0, 0, 1])
    paths = row.run(unit, 0)
    ((model, groups),) = fitted
    assert groups is None and model.session_groups_ == (0, 1, 2)
    assert (model.adapt_prior, model.n_init, model.anneal) == (ADAPT_PRIOR, PERSON_RESTARTS, ANNEAL)
    for i, (X, path) in enumerate(zip(data.sessions, paths, strict=True)):
        own = SARM.from_params(model.group_params_[i])
        np.testing.assert_array_equal(path, own.decode(X, "viterbi", 5))  # 0.5 s at 10 Hz


def test_adapted_annealed_motif_row_gives_every_recording_one_version_for_its_documents(
    fitted_sarms,
):
    from keymotion.datasets import make_motif_sessions
    from keymotion.evaluate import ADAPT_PRIOR, ANNEAL, METHODS
    from keymotion.pipeline import METHODS as LEARNER_METHODS

    fitted = fitted_sarms
    row = {(m.task, m.key): m for m in METHODS}[("motif", "keymotion-mdl-adapted-annealed")]
    d = make_motif_sessions(n_per_topic=1, n_frames=400, random_state=0)
    recordings = d.sessions[:2]
    unit = MotifUnit("m", recordings, {}, [[0, 1]], document_frames=200)  # two documents each
    row.run(unit, 0)
    ((model, groups),) = fitted
    assert (model.adapt_prior, model.anneal) == (ADAPT_PRIOR, ANNEAL)
    assert model.n_init == LEARNER_METHODS["keymotion"]["n_init"]
    assert list(groups) == [0, 0, 1, 1]  # the documents of one recording share its version


def test_bench_demo_gives_the_same_runs_in_several_processes(monkeypatch, tmp_path, capsys):
    import sys
    from pathlib import Path

    bench = _script("bench_demo")
    monkeypatch.setitem(sys.modules, "bench_demo", bench)  # the workers import it by name
    monkeypatch.syspath_prepend(str(Path(bench.__file__).parent))
    one = list(bench.run_all(["paper"], [0, 1], "paper", None, jobs=1))
    two = list(bench.run_all(["paper"], [0, 1], "paper", None, jobs=2))

    def without_time(results):
        return [{**r, "runs": [{**x, "seconds": None} for x in r["runs"]]} for r in results]

    assert without_time(one) == without_time(two)
    assert [x["seed"] for x in two[0]["runs"]] == [0, 1] and two[0]["setting"] == "paper"
    for bad, message in ((["--jobs", "0"], "--jobs must be 1 or more"), (["--only", "x"], "'x'")):
        with pytest.raises(SystemExit):
            bench.main([*bad, "--seeds", "1", "--out", str(tmp_path)])
        assert message in capsys.readouterr().err


def test_bench_demo_runs_a_file_of_gestures_with_the_person_options(monkeypatch, tmp_path):
    """--vocabulary FILE: the sixth written out is the built-in sixth; --noise-mm wins."""
    import argparse
    import json
    import sys
    from pathlib import Path

    from keymotion.tutor import SimulatedTutor, person_mapping, sixth_vocabulary

    bench = _script("bench_demo")
    monkeypatch.setitem(sys.modules, "bench_demo", bench)
    path = tmp_path / "six.json"
    written = person_mapping(SimulatedTutor(sixth_vocabulary(), rest_s=(1.0, 4.0)))
    path.write_text(json.dumps(written))
    assert bench.vocabulary_option(str(path)) == str(path)
    tutor = bench.simulated_person(str(path), {"noise_mm": 3.0})
    assert tutor.vocabulary.names == sixth_vocabulary().names
    assert (tutor.rest_s, tutor.noise_mm) == ((1.0, 4.0), 3.0)  # the file's, and the option's
    same = bench.simulated_person("sixth", {"noise_mm": 3.0, "rest_s": (1.0, 4.0)})
    rng = [np.random.default_rng(2) for _ in range(2)]
    a, b = (t.record_sessions(r, n_per_topic=1) for t, r in zip((tutor, same), rng, strict=True))
    assert all(np.array_equal(x.X, y.X) for x, y in zip(a, b, strict=True))
    with pytest.raises(argparse.ArgumentTypeError, match="neither a vocabulary"):
        bench.vocabulary_option(str(Path(tmp_path) / "none.toml"))


def test_bench_rest_rules_helpers(monkeypatch):
    import sys
    from pathlib import Path

    demo = _script("bench_demo")
    monkeypatch.setitem(sys.modules, "bench_demo", demo)
    monkeypatch.syspath_prepend(str(Path(demo.__file__).parent))
    bench = _script("bench_rest_rules")
    # rest, spread, number of bouts, as choose_bout_rest gives them (up to its stop)
    kept = np.array([[5, 0.50, 9], [6, 0.42, 8], [8, 0.45, 8], [20, 0.44, 7], [24, 0.6, 7]],
                    dtype=float)  # fmt: skip
    assert bench.longest_within(kept, 0.03) == 20  # 0.42 + 0.03 admits 6, 8 and 20
    assert bench.longest_within(kept, 0.0) == 6
    # runs of one count: 5 (to 6), 6 (to 20, the longest in log rest), 20 (open: not counted)
    assert bench.most_persistent(kept) == 6
    assert bench.most_persistent(kept[:1]) is None
    lengths = [[10, 10, 10, 40], [12, 20]]
    scale, se = bench.robust_spread_se(lengths)
    assert scale == pytest.approx(np.std(np.log([12, 20])) / 2)  # the first's MAD is 0
    assert se > 0 and np.isnan(bench.robust_spread_se([[5]])[0])
    assert set(bench.RULES) >= {"default", "se"} and bench.RULES["default"] == {}


def test_bench_ablation_takes_one_part_from_the_demo_per_row(monkeypatch, tmp_path):
    """benchmarks/bench_ablation.py: the first row is keymotion demo's, every other differs."""
    import inspect
    import json
    import sys
    from pathlib import Path

    from keymotion.experiment import run_experiment
    from keymotion.pipeline import KeyMotionLearner

    demo = _script("bench_demo")
    monkeypatch.setitem(sys.modules, "bench_demo", demo)  # bench_ablation imports it by name
    monkeypatch.syspath_prepend(str(Path(demo.__file__).parent))
    ablation = _script("bench_ablation")
    rows = ablation.ABLATION
    default, *others = rows
    main_row = next(name for name in demo.SETTINGS if name.startswith("keymotion (learned Z"))
    assert rows[default] == demo.SETTINGS[main_row]
    assert all(rows[name] != rows[default] for name in others)
    # --aligned: the method before 2026-12-25 (sixth session), whose "not aligned" row is today's
    before = ablation.ABLATION_ALIGNED
    aligned_row = next(name for name in demo.SETTINGS if "align=True: the method before" in name)
    assert before[ablation.ALIGNED_DEFAULT] == demo.SETTINGS[aligned_row]
    assert before["occurrences not aligned to the key motion"] == rows[default]
    interaction = set(inspect.signature(run_experiment).parameters)
    for kwargs in rows.values():  # every row's settings are the learner's parameters
        KeyMotionLearner(**{k: v for k, v in kwargs.items() if k not in interaction})

    # the last column pairs runs by vocabulary and seed: +0.1, -0.1 and +0.01 against the first
    def row(f1):
        return {"paper": {"runs": [dict(motif_f1=f, exact=True, all_motions_kept=f > 0.5)
                                   for f in f1]}}  # fmt: skip

    known = {"a": row([0.5, 0.9, 0.8]), "b": row([0.6, 0.8, 0.81])}
    assert ablation.table(known, ["paper"]).splitlines()[2:] == [
        "| a | 0.73 | 0.733 | 3/3 | 2/3 | 0 / 0 |",
        "| b | 0.74 | 0.737 | 3/3 | 3/3 | 1 / 1 |",
    ]

    out = tmp_path / "ablation"
    argv = ["--seeds", "1", "--vocabulary", "paper", "--only", "default", "no practice"]
    assert ablation.main([*argv, "--out", str(out), "--figure", str(tmp_path / "a.png")]) == 0
    table = out.with_suffix(".md").read_text()
    lines = table.splitlines()
    assert lines[0] == "| without | paper | mean F1 | exact | both kept | F1 up / down |"
    assert lines[2].endswith(" | 0 / 0 |")  # the default against itself
    assert [line.split(" | ")[0] for line in lines[2:]] == [
        f"| {default}",
        "| no practice: each key motion performed as it is",
    ]
    record = json.loads(out.with_suffix(".json").read_text())
    f1 = record["rows"][default]["paper"]["runs"][0]["motif_f1"]
    assert lines[2].split(" | ")[1] == f"{f1:.2f}"
    assert (tmp_path / "a.png").stat().st_size > 0
    out.with_suffix(".md").unlink()
    assert ablation.main(["--replot", str(out)]) == 0  # the same table from the JSON
    assert out.with_suffix(".md").read_text() == table
