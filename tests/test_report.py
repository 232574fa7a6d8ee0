"""report.html and the plotting functions behind it."""

from __future__ import annotations

import base64
import re
import sys

import numpy as np
import pytest

from keymotion import SARM, KeyMotionLearner, plotting
from keymotion.datasets import make_motif_sessions
from keymotion.errors import InvalidInputError
from keymotion.io import SessionInfo, load_model, save_learner
from keymotion.report import choose_session, render_report, write_report

FAST = {"n_states": 6, "n_iter": 10, "random_state": 0}


@pytest.fixture(scope="module")
def fitted(motif):
    return KeyMotionLearner(**FAST).fit(motif)


@pytest.fixture(scope="module")
def folder(tmp_path_factory, fitted, motif):
    root = tmp_path_factory.mktemp("report") / "model"
    missing = {
        "n_missing": 4,
        "dropped_start": 1,
        "dropped_end": 0,
        "gaps": [{"channel": "z", "start": 40, "stop": 43}],
    }
    sessions = [
        SessionInfo(
            f"s{i}.csv", len(X), 1 if i == 0 else 0, len(X) + (i == 0), missing if i == 0 else {}
        )
        for i, X in enumerate(motif)
    ]
    save_learner(
        fitted, root, channels=("x", "y", "z"), rate=25.0, units="mm", sessions=sessions, data=motif
    )
    return root


@pytest.fixture(scope="module")
def html(folder):
    return write_report(folder, max_keywords=1).read_text()


def _images(text):
    return [
        (alt, base64.b64decode(data))
        for alt, data in re.findall(r'<img alt="([^"]*)" src="data:image/png;base64,([^"]+)"', text)
    ]


def test_report_is_self_contained_with_every_figure(html):
    images = _images(html)
    alts = [a for a, _ in images]
    assert alts == [
        "decoded states and recorded series",
        "posterior probabilities",
        "generated versus recorded series",
        alts[3],
        "EM log-likelihood",
        "state durations",
    ]
    assert alts[3].startswith("key motion of keyword")
    assert all(png.startswith(b"\x89PNG\r\n\x1a\n") for _, png in images)
    assert len(re.findall(r"<img ", html)) == len(images)  # every image is embedded
    assert not re.search(r'(src|href)="(?!data:|#)', html)
    assert "<script" not in html and "<link" not in html and "@import" not in html


def test_report_tables(html, fitted):
    assert "Showing the first 1 of" in html  # --max-keywords is said, not silent
    for r, kw in enumerate(fitted.keywords_, start=1):
        entry = fitted.extraction_.wordlist[kw]
        row = re.search(rf"<tr><td>{r}</td>.*?</tr>", html).group(0)
        assert str(list(kw)) in row and f"<td>{entry.df1}</td><td>{entry.df2}</td>" in row
        assert f"<td>{entry.score:.3f}</td>" in row
        assert f"<td>{len(fitted.occurrences_[kw])}</td>" in row
    # Missing samples of the first file, and that its time axis starts after the dropped row.
    assert "4 missing, 1 gap(s) interpolated, 1 frame(s) dropped at the start" in html
    assert "x, y, z (mm)" in html and "25 Hz" in html


def test_report_session_choice(folder, fitted):
    saved = load_model(folder)
    counts = [
        sum(o.session == i for occ in fitted.occurrences_.values() for o in occ) for i in range(9)
    ]
    assert choose_session(saved) == int(np.argmax(counts))
    assert choose_session(saved, "s3.csv") == 3
    assert choose_session(saved, "4") == 4
    with pytest.raises(InvalidInputError, match=r"no training session 'x'; .* index 0..8"):
        choose_session(saved, "x")


def test_report_without_training_data_and_with_interaction(tmp_path, fitted):
    save_learner(fitted, tmp_path / "m")
    saved = load_model(tmp_path / "m")
    kw = fitted.keywords_[0]
    inter = {
        "kept": [list(kw)],
        "evidence": [{"action": list(kw), "n_positive": 4, "n_trials": 5}],
        "responses": {",".join(map(str, kw)): [1, 2]},
    }
    text = render_report(saved, interaction=inter, max_keywords=0)
    assert "training recordings are not stored with this model" in text
    assert [a for a, _ in _images(text)] == ["EM log-likelihood", "state durations"]
    assert '<span class="kept">kept</span>' in text and "<td>4/5</td>" in text
    assert text.count('class="dropped"') == len(fitted.keywords_) - 1
    assert "more than half of its demonstrations" in text and "confirmation" not in text
    # keymotion's filter: contingency against idle windows, confirmed in a second round.
    inter["rule"] = {"name": "ContingencyRule", "alpha": 0.05, "against": "idle"}
    inter["screened"] = [list(kw)]
    inter["confirmation"] = {
        "evidence": [{"action": list(kw), "n_positive": 3, "n_trials": 5}],
        "baseline": [],
    }
    text = render_report(saved, interaction=inter, max_keywords=0)
    assert "<th>confirmation</th>" in text and "<td>4/5</td><td>3/5</td>" in text
    assert "Fisher" in text and "more than half" not in text
    assert text.count("<td>-</td>") == len(fitted.keywords_) - 1  # not screened in


def test_report_says_what_a_joined_motion_performs(tmp_path):
    from keymotion.tutor import SimulatedTutor, held_out_vocabulary

    tutor = SimulatedTutor(vocabulary=held_out_vocabulary())
    data = [r.X for r in tutor.record_sessions(np.random.default_rng(0), n_per_topic=4)]
    # as found, before the noise floor (the default since 2026-12-25 reads the circle whole)
    learner = KeyMotionLearner.from_method(
        "keymotion-positions", random_state=0, n_init=1, noise_floor=None
    )
    learner.fit(data)
    changed = [k for k in learner.keywords_ if learner.motions_[k].letters != k]
    assert changed, "the data must have a keyword performed twice in one go"
    save_learner(learner, tmp_path / "m", data=data)
    text = render_report(load_model(tmp_path / "m"), max_keywords=len(learner.keywords_))
    assert text.count("Performed as") == len(changed)
    assert f"Performed as {list(learner.motions_[changed[0]].letters)}" in text
    # the positions method chose its rest between movements: the report shows the curve
    assert "rest choice curve" in [alt for alt, _ in _images(text)]


def test_rest_choice_figure_marks_the_chosen_rest():
    curve = np.array([[2, 0.5], [5, 0.3], [12, 0.1], [30, 0.4]])
    fig = plotting.plot_rest_choice(curve, 12, rate=25.0)
    assert "0.48 s" in fig.axes[0].get_title() and "(s)" in fig.axes[0].get_xlabel()
    assert fig.axes[0].get_xscale() == "log"
    marks = [ln.get_xdata()[0] for ln in fig.axes[0].lines if len(set(ln.get_xdata())) == 1]
    assert marks == [pytest.approx(12 / 25.0)]
    assert "12 frames" in plotting.plot_rest_choice(curve, 12).axes[0].get_title()
    bouts = np.array([[12, 0.4, 30], [20, 0.2, 25], [25, 0.3, 24]])
    fig = plotting.plot_rest_choice(curve, 12, bout_curve=bouts, bout_chosen=20)
    ax = fig.axes[0]
    marks = [ln.get_xdata()[0] for ln in ax.lines if len(set(ln.get_xdata())) == 1]
    assert marks == [12, 20]
    assert ax.get_title() == "Rest: 12 frames cuts occurrences, 20 frames ends movements"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "occurrences",
        "whole movements",
    ]


# --------------------------------------------------------------------------- figures


def _texts(fig):
    out = [fig.get_suptitle()]
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        out += [t.get_text() for t in ax.texts]
    for leg in fig.legends:
        out += [t.get_text() for t in leg.get_texts()]
    return [t for t in out if t]


def test_state_figure_has_strip_keyword_row_units_and_legend(fitted, motif):
    X = motif[0]
    states = fitted.model_.decode(X)
    states[0] = -1
    fig = plotting.plot_states(
        X,
        states,
        n_states=6,
        rate=25.0,
        channels=("x", "y", "z"),
        units="mm",
        spans=[(10, 60, "#1")],
    )
    texts = _texts(fig)
    assert {"state", "keywords", "x (mm)", "y (mm)", "z (mm)", "time (s)", "#1"} <= set(texts)
    assert [f"state {j}" for j in range(6)] == [t for t in texts if t.startswith("state ")]
    strip = fig.axes[0].images[0].get_array()
    assert strip.mask[0, 0] and not strip.mask[0, 1:].any()  # frame 0 has no state: blank
    np.testing.assert_array_equal(strip.data[0, 1:], states[1:])
    assert fig.axes[-1].get_xlim() == (0.0, (len(X) - 1) / 25.0)


def test_time_axis_in_frames_without_a_rate(motif):
    fig = plotting.plot_posterior(np.full((50, 3), 1 / 3))
    assert fig.axes[1].get_xlabel() == "frame"
    assert fig.axes[0].get_ylabel() == "posterior\nprobability"
    assert fig.axes[0].get_legend().get_title().get_text() == "state"


def test_generated_series_replays_the_document(fitted, motif):
    X = motif[0]
    doc = fitted.documents_[0]
    G = plotting.generated_series(fitted.model_.params_, doc, X)
    assert G.shape == (1 + doc.n_frames, 3)
    np.testing.assert_array_equal(G[0], X[doc.starts[0] - 1])
    R = plotting.generated_series(fitted.model_.params_, doc, X, restart=True)
    # A restarted run starts from the data: its first step is one AR step from the data.
    a, st = doc.letters[1], int(doc.starts[1])
    A = fitted.model_.params_.A[a]
    step = A @ np.concatenate([X[st - 1], [100.0]])
    np.testing.assert_allclose(R[st - doc.starts[0] + 1], step)
    fig = plotting.plot_generated(X, G, offset=0, restarted=R, rate=25.0, units="mm")
    assert "generated by the SARM" in _texts(fig) and "recorded" in _texts(fig)


def test_keyword_motion_figure(fitted, motif):
    kw = fitted.keywords_[0]
    motion = fitted.motion(kw)
    occ = [motif[o.session][o.start - 1 : o.stop] for o in fitted.occurrences_[kw]]
    fig = plotting.plot_keyword_motion(
        motion, occ, n_states=6, rate=25.0, channels=("x", "y", "z"), units="mm"
    )
    texts = _texts(fig)
    assert f"occurrences in the data ({len(occ)})" in texts
    assert {f"generated, state {a}" for a in kw} <= set(texts)
    assert "time from start (s)" in texts and "z (mm)" in texts
    assert fig.axes[0].name == "3d"


def test_loglik_and_duration_figures(fitted):
    fig = plotting.plot_loglik(fitted.model_.loglik_history_)
    line = fig.axes[0].lines[0]
    np.testing.assert_array_equal(line.get_ydata(), fitted.model_.loglik_history_)
    assert fig.axes[0].get_xlabel() == "EM iteration"
    fig = plotting.plot_durations(fitted.documents_, 6, rate=25.0)
    runs = sum(len(d) for d in fitted.documents_)
    counted = sum(
        int(sum(p.get_height() for p in ax.patches)) for ax in fig.axes if ax.get_visible()
    )
    assert counted == runs
    assert any("run duration (s)" == ax.get_xlabel() for ax in fig.axes)


def test_loglik_figure_marks_the_annealed_iterations():
    data = make_motif_sessions(n_per_topic=2, n_frames=200, random_state=3)
    model = SARM(n_states=4, n_iter=8, anneal=0.1, random_state=0).fit(data.sessions)
    fig = plotting.plot_loglik(model.loglik_history_, annealed=4)
    solid, hollow = fig.axes[0].lines
    np.testing.assert_array_equal(solid.get_xdata(), np.arange(4, 9))  # the model's own
    np.testing.assert_array_equal(hollow.get_xdata(), np.arange(5))  # tempered, joined on
    assert hollow.get_markerfacecolor() == "white"
    assert "once annealing ends" in fig.axes[0].get_title()
    assert len(plotting.plot_loglik(model.loglik_history_).axes[0].lines) == 1


def test_report_of_an_annealed_model_says_which_values_are_tempered(tmp_path, motif, html):
    learner = KeyMotionLearner(**FAST, anneal=0.1).fit(motif)
    save_learner(learner, tmp_path / "m")
    text = render_report(load_model(tmp_path / "m"), max_keywords=0)
    assert f"the first {FAST['n_iter'] // 2} values (hollow) are those of the tempered" in text
    assert "EM was annealed" not in html  # a plain fit says nothing of it


def test_missing_matplotlib_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(plotting.MissingDependencyError, match=r'pip install "keymotion\[plot\]"'):
        plotting.plot_loglik([1.0, 2.0])


def test_core_never_imports_plotting():
    import subprocess

    code = (
        "import sys, keymotion, keymotion.io, keymotion.readers; "
        "print(any(m.startswith('matplotlib') for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_report_draws_a_rest_relative_model_against_what_it_models(tmp_path, motif, monkeypatch):
    """With rest_anchor the states generate positions less the rest posture: drawn against those."""
    from keymotion.movement import rest_posture
    from keymotion.pipeline import method_settings

    learner = KeyMotionLearner(
        **method_settings("keymotion-positions", n_states=4, n_iter=3, n_init=1), rest_anchor=25,
        random_state=0,
    ).fit(motif)  # fmt: skip
    save_learner(learner, tmp_path / "m", data=motif, rate=25.0)
    drawn = []
    plot = plotting.plot_generated
    monkeypatch.setattr(
        plotting, "plot_generated", lambda X, G, **k: drawn.append(X) or plot(X, G, **k)
    )
    write_report(tmp_path / "m", max_keywords=1)
    (X,) = drawn
    shown = [x for x in motif if len(x) == len(X)]
    assert any(np.allclose(X, x - rest_posture(x, 25)) for x in shown)
    assert not any(np.allclose(X, x) for x in shown)
