"""A self-contained HTML report of a model folder (figures embedded as PNG; the ``plot`` extra).

:func:`write_report` reads a folder written by ``keymotion learn`` (or
:func:`keymotion.io.save_learner` with ``data=``) and writes ``report.html``:
one file, no external resources, that opens in any browser. It shows the
figures of the paper (Taniguchi et al. 2008, Figs. 8–13) for the learned
model, the keyword table, the EM log-likelihood and the state durations, each
with a short explanation for readers new to the method.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__, plotting
from ._types import FloatArray, Letters
from .errors import InvalidInputError
from .io import SavedModel, letters_key, load_model
from .keywords import ExtractorConfig
from .movement import rest_posture
from .sarm import annealing_schedule

__all__ = ["choose_session", "render_report", "write_report"]

#: Keywords drawn as figures (all are in the table).
DEFAULT_MAX_KEYWORDS = 12

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0;
       color: #222; background: #fafafa; line-height: 1.45; }
main { max-width: 1160px; margin: 0 auto; padding: 1.5rem 2rem 3rem; background: #fff; }
h1 { margin-bottom: .2rem; } h2 { margin-top: 2.4rem; border-bottom: 1px solid #ddd; }
h3 { margin-top: 1.8rem; }
p.lead { color: #555; margin-top: 0; }
.explain { background: #f3f6fa; border-left: 4px solid #4c72b0; padding: .6rem 1rem;
           margin: .8rem 0 1rem; font-size: .95rem; }
.note { background: #fff6e5; border-left: 4px solid #e0a030; padding: .5rem 1rem; }
table { border-collapse: collapse; margin: .6rem 0 1rem; font-size: .92rem; }
th, td { border: 1px solid #ddd; padding: .3rem .6rem; text-align: right; }
th { background: #f0f0f0; } td.l, th.l { text-align: left; }
tr.dropped td { color: #888; }
.kept { color: #1a7f37; font-weight: 600; } .dropped-tag { color: #888; }
img { max-width: 100%; height: auto; display: block; margin: .4rem 0; }
code { background: #f0f0f0; padding: 0 .25rem; border-radius: 3px; }
nav a { margin-right: 1rem; }
"""


def _img(fig: Any, alt: str) -> str:
    png = plotting.figure_png(fig)
    b64 = base64.b64encode(png).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{b64}">'


def _e(text: object) -> str:
    return html.escape(str(text))


def _seconds(frames: int, rate: float | None) -> str:
    return f"{frames / rate:.2f} s" if rate else f"{frames} frames"


def choose_session(saved: SavedModel, session: str | int | None = None) -> int:
    """Index of the session to draw: by name or 0-based index, else the one with most keywords.

    Raises
    ------
    InvalidInputError
        If ``session`` names no training session.
    """
    names = saved.session_names
    if session is None:
        counts = np.zeros(len(names), dtype=int)
        for occs in saved.learner.occurrences_.values():
            for o in occs:
                counts[o.session] += 1
        return int(np.argmax(counts)) if counts.size else 0
    if isinstance(session, str) and session in names:
        return names.index(session)
    try:
        i = int(session)
    except ValueError:
        i = -1
    if 0 <= i < len(names):
        return i
    raise InvalidInputError(
        f"no training session {session!r}; give a name ({', '.join(names[:5])}"
        f"{', ...' if len(names) > 5 else ''}) or an index 0..{len(names) - 1}."
    )


def _states_of(saved: SavedModel, i: int, T: int) -> np.ndarray:
    doc = saved.learner.documents_[i]
    states = np.full(T, -1, dtype=np.int64)
    if len(doc):
        a = int(doc.starts[0])
        states[a : a + doc.n_frames] = doc.states()
    return states


def _interaction(directory: Path) -> dict[str, Any] | None:
    path = directory / "interaction.json"
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    if not isinstance(record, dict) or record.get("format") != "keymotion.interaction":
        return None
    return record


def _selection(directory: Path) -> dict[str, Any] | None:
    """``selection.json`` written by ``keymotion learn --states auto``, if there and sound."""
    path = directory / "selection.json"
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    keys = ("candidates", "bic", "best", "criterion")
    if not isinstance(record, dict) or record.get("format") != "keymotion.selection":
        return None
    if not all(k in record for k in keys) or len(record["candidates"]) != len(record["bic"]):
        return None
    return record


def _filter_note(rule: str, confirmed: bool) -> str:
    """What the report's "filter", "reactions" and "confirmation" columns mean."""
    if rule == "ContingencyRule":
        how = (
            "kept if some keyword recognised in the person's reactions followed its "
            "demonstrations more often than it appears when the robot shows nothing (idle "
            "windows; one-sided Fisher test)"
        )
    elif rule == "MajorityRule" or not rule:
        how = "kept if the person reacted with a keyword to more than half of its demonstrations"
    else:
        how = f"kept by the {_e(rule)} rule"
    note = (
        '"filter": whether the keyword survived the reaction filter of <code>keymotion '
        f"demo</code>, {how}"
    )
    if confirmed:
        note += ", and kept again in a confirmation round of new demonstrations and idle windows"
    note += '. "reactions" counts the demonstrations that drew a reaction with a keyword'
    if confirmed:
        note += '; "confirmation" the same in the confirmation round ("-": not screened in)'
    return note + "."


def render_report(
    saved: SavedModel,
    data: Sequence[FloatArray] | None = None,
    *,
    interaction: dict[str, Any] | None = None,
    session: str | int | None = None,
    max_keywords: int = DEFAULT_MAX_KEYWORDS,
) -> str:
    """The report as one HTML string.

    Parameters
    ----------
    saved : SavedModel
        From :func:`keymotion.io.load_model`.
    data : sequence of ndarray, optional
        The training sessions (default: ``saved.training_data()``). Without
        them the figures that show data are left out.
    interaction : dict, optional
        An ``interaction.json`` record (``keymotion demo``): adds kept/dropped.
    session : str or int, optional
        The session drawn in the per-session figures (default: the one with
        most keyword occurrences).
    max_keywords : int
        Keywords drawn as figures (all are listed in the table).
    """
    learner = saved.learner
    model = learner.model_
    M = model.n_states
    rate, units, channels = saved.rate, saved.units, saved.channels
    data = saved.training_data() if data is None else list(data)
    names = saved.session_names
    i = choose_session(saved, session)
    kept: set[Letters] | None = None
    evidence: dict[Letters, tuple[int, int]] = {}
    confirmation: dict[Letters, tuple[int, int]] | None = None
    responses: dict[str, list[int]] = {}
    rule_name = ""
    if interaction is not None:
        kept = {tuple(k) for k in interaction.get("kept", [])}
        for ev in interaction.get("evidence", []):
            evidence[tuple(ev["action"])] = (int(ev["n_positive"]), int(ev["n_trials"]))
        if "confirmation" in interaction:
            confirmation = {
                tuple(ev["action"]): (int(ev["n_positive"]), int(ev["n_trials"]))
                for ev in interaction["confirmation"].get("evidence", [])
            }
        responses = dict(interaction.get("responses", {}))
        rule_name = str(interaction.get("rule", {}).get("name", ""))

    parts: list[str] = []
    add = parts.append
    n_frames = sum(s.n_frames for s in saved.sessions)
    hist = np.asarray(model.loglik_history_)
    cfg = learner.extraction_.config
    add("<h1>keymotion report</h1>")
    add(
        f'<p class="lead">Model folder <code>{_e(saved.path)}</code> &middot; keymotion '
        f"{_e(saved.metadata.get('keymotion_version', __version__))}</p>"
    )
    add(
        '<nav><a href="#data">Data &amp; states</a><a href="#posterior">Posteriors</a>'
        '<a href="#generated">Generated vs recorded</a><a href="#keywords">Keywords</a>'
        '<a href="#motions">Key motions</a><a href="#fit">Model fit</a></nav>'
    )
    add(
        '<div class="explain"><b>What you are looking at.</b> keymotion learns recurring '
        "motions (<i>key motions</i>) from continuous, unsegmented recordings, as Taniguchi et "
        "al. (2008) proposed. A <b>switching autoregressive model</b> (SARM) explains the motion "
        f"as a sequence of {M} simple linear regimes (<i>states</i>, numbered 0&ndash;{M - 1}). "
        "Writing the most likely state of every frame, with repeats collapsed, turns each "
        "recording into a <b>document</b> of letters. A dictionary-free <b>keyword "
        "extractor</b> then finds the letter sequences that repeat within recordings but not "
        "in too many of them: the <b>keywords</b>. Each keyword can be played back as a motion "
        "by running its states one after the other.</div>"
    )
    rows = [
        ("recordings (sessions)", len(names)),
        ("frames", f"{n_frames} ({_seconds(n_frames, rate)})"),
        ("channels", ", ".join(channels) + (f" ({units})" if units else "")),
        ("sampling rate", f"{rate:g} Hz" if rate else "unknown (time axes in frames)"),
        ("states M", M),
        ("AR order p", model.order),
        ("EM iterations", f"{model.n_iter_}"),
        ("final log-likelihood", f"{hist[-1]:.6g}" if hist.size else "-"),
        ("keyword extractor", _extractor_text(cfg)),
        ("word list", f"{len(learner.extraction_.wordlist)} n-grams"),
        ("keywords", len(learner.keywords_)),
    ]
    add(
        "<table>"
        + "".join(f'<tr><th class="l">{_e(a)}</th><td class="l">{_e(b)}</td></tr>' for a, b in rows)
        + "</table>"
    )

    add("<h3>Recordings</h3>")
    occ_count = np.zeros(len(names), dtype=int)
    for occs in learner.occurrences_.values():
        for o in occs:
            occ_count[o.session] += 1
    add(
        '<table><tr><th class="l">session (file)</th><th>frames</th><th>duration</th>'
        '<th>letters</th><th>keyword occurrences</th><th class="l">missing samples</th></tr>'
    )
    for k, s in enumerate(saved.sessions):
        miss = s.missing or {}
        note = _missing_text(miss)
        add(
            f'<tr><td class="l">{_e(s.name)}</td><td>{s.n_frames}</td>'
            f"<td>{_e(_seconds(s.n_frames, rate))}</td><td>{len(learner.documents_[k])}</td>"
            f'<td>{occ_count[k]}</td><td class="l">{_e(note)}</td></tr>'
        )
    add("</table>")

    # ---------------------------------------------------------------- per-session figures
    X = data[i] if data is not None else None
    name = names[i]
    shift = saved.sessions[i].first_row
    add('<h2 id="data">1. A recording and its decoded states (paper Fig. 8)</h2>')
    why = "the recording with the most keyword occurrences" if session is None else "as asked"
    add(
        f'<div class="explain">Session <b>{_e(name)}</b> ({why}; choose another with '
        "<code>keymotion report DIR --session NAME</code>). The coloured strip on top is the "
        "most likely state of every frame; each number is a state (a letter of the document). "
        "The grey bars below it mark where a keyword was found; #n is the keyword's row in "
        "the keyword table (section 4). Below, each channel of the recording over time, "
        "with dotted lines where keywords start and end. A blank start means the frame has "
        "no state: the first frame only serves as the predecessor of the second.</div>"
    )
    if shift:
        add(
            f'<p class="note">Time 0 is row {shift} of the file: the {shift} row(s) before it '
            "were dropped because samples were missing.</p>"
        )
    if X is None:
        add(_no_data())
    else:
        states = _states_of(saved, i, len(X))
        spans = sorted(
            (o.start, o.stop, f"#{r}")
            for r, kw in enumerate(learner.keywords_, start=1)
            for o in learner.occurrences_[kw]
            if o.session == i
        )
        fig = plotting.plot_states(
            X,
            states,
            n_states=M,
            rate=rate,
            channels=channels,
            units=units,
            spans=spans,
            title=f"{name}: decoded states (top) and the recorded series",
        )
        add(_img(fig, "decoded states and recorded series"))

        add('<h2 id="posterior">2. How sure the model is (paper Fig. 10)</h2>')
        add(
            '<div class="explain">The posterior probability <i>W<sub>t</sub><sup>j</sup></i> = '
            "Pr(state <i>j</i> at frame <i>t</i> | the whole recording) for every state, as "
            "lines (top) and as a map (bottom, dark = probable). Where one state is close to "
            "1 the segmentation is clear; where several share the probability the model hesitates "
            "between regimes.</div>"
        )
        W = model.posterior(X)
        add(
            _img(
                plotting.plot_posterior(
                    W, rate=rate, title=f"{name}: posterior probability of every state"
                ),
                "posterior probabilities",
            )
        )

        add('<h2 id="generated">3. What the states alone reproduce (paper Fig. 9)</h2>')
        add(
            '<div class="explain">Red: the motion the SARM generates when it runs the decoded '
            "states of this recording, each for as long as it lasted, without looking at the "
            "data again (a noise-free rollout from the first frame). Black: the recording. "
            "Small timing errors accumulate, so the red line drifts. Blue dashes: the same "
            "rollout restarted from the recorded position at the start of every run, which "
            "shows how well each regime describes its own stretch of motion.</div>"
        )
        doc = learner.documents_[i]
        if len(doc):
            params = model.params_
            # With rest_anchor the states model the positions less the rest posture:
            # they generate those, and are drawn against those.
            modelled = X if model.rest_anchor is None else X - rest_posture(X, model.rest_anchor)
            G = plotting.generated_series(params, doc, modelled)
            R = plotting.generated_series(params, doc, modelled, restart=True)
            relative = "" if model.rest_anchor is None else " (relative to the rest posture)"
            fig = plotting.plot_generated(
                modelled,
                G,
                offset=int(doc.starts[0]) - model.order,
                restarted=R,
                states=states,
                n_states=M,
                rate=rate,
                channels=channels,
                units=units,
                title=f"{name}: generated from the decoded states vs recorded{relative}",
            )
            add(_img(fig, "generated versus recorded series"))

    # ---------------------------------------------------------------- keywords
    add('<h2 id="keywords">4. Keywords</h2>')
    dfs = (
        "For every letter sequence (n-gram) of the documents, <b>DF1</b> is the number of "
        "recordings it occurs in and <b>DF2</b> the number it occurs in at least twice. "
    )
    if isinstance(cfg, ExtractorConfig):
        add(
            f'<div class="explain">{dfs}A sequence that repeats within a recording once it '
            "has appeared (high DF2/DF1) is likely a unit of its own; the <b>score</b> is "
            f"log<sub>2</sub>(min(UB, DF2/DF1)) with UB = {cfg.ub:g}. Each document is cut "
            "into the sequences that maximise the total score; a piece of at least two "
            f"letters is a <b>keyword</b> if DF2/DN &lt; F_max = {cfg.fmax:g} (it is not "
            f"everywhere, DN = {learner.extraction_.n_documents} recordings) and its score "
            f"exceeds score_min = {cfg.score_min:g}.</div>"
        )
    else:
        add(
            f'<div class="explain">{dfs}The keywords were found by MDL chunking '
            "(<code>keymotion.chunking</code>): the word list is the lexicon that describes "
            "all documents in the fewest bits, and its multi-letter words are the keywords."
            "</div>"
        )
    if not learner.keywords_:
        add(
            '<p class="note">No keyword was found. Try more recordings, fewer states '
            "(<code>--states</code>), more EM iterations (<code>--iters</code>) or a lower "
            "<code>--ma</code>.</p>"
        )
    else:
        head = (
            '<tr><th>#</th><th class="l">keyword (states)</th><th>length</th><th>DF1</th>'
            "<th>DF2</th><th>DF2/DF1</th><th>score</th><th>occurrences</th>"
            "<th>recordings</th><th>motion length</th>"
        )
        if kept is not None:
            head += '<th class="l">filter</th><th>reactions</th>'
            if confirmation is not None:
                head += "<th>confirmation</th>"
        add("<table>" + head + "</tr>")
        for r, kw in enumerate(learner.keywords_, start=1):
            entry = learner.extraction_.wordlist[learner.read_as(kw)]
            occs = learner.occurrences_[kw]
            motion = learner.motions_[kw]
            cells = (
                f'<td>{r}</td><td class="l"><a href="#kw-{letters_key(kw)}">'
                f"{_e(list(kw))}</a></td><td>{len(kw)}</td><td>{entry.df1}</td>"
                f"<td>{entry.df2}</td><td>{entry.adapt:.3f}</td><td>{entry.score:.3f}</td>"
                f"<td>{len(occs)}</td><td>{len({o.session for o in occs})}</td>"
                f"<td>{_e(_seconds(len(motion.trajectory), rate))}</td>"
            )
            cls = ""
            if kept is not None:
                is_kept = kw in kept
                cls = "" if is_kept else ' class="dropped"'
                tag = (
                    '<span class="kept">kept</span>'
                    if is_kept
                    else ('<span class="dropped-tag">dropped</span>')
                )
                pos, n = evidence.get(kw, (0, 0))
                cells += f'<td class="l">{tag}</td><td>{pos}/{n}</td>'
                if confirmation is not None:
                    again = confirmation.get(kw)
                    cells += "<td>-</td>" if again is None else f"<td>{again[0]}/{again[1]}</td>"
            add(f"<tr{cls}>{cells}</tr>")
        add("</table>")
        if kept is not None:
            add(f"<p>{_filter_note(rule_name, confirmation is not None)}</p>")
            for a, resp in responses.items():
                add(
                    f"<p>Role reversal: when the person shows [{_e(a)}], the robot answers "
                    f"{_e(resp)}.</p>"
                )

    # ---------------------------------------------------------------- key motions
    add('<h2 id="motions">5. Key motions (paper Figs. 11&ndash;13)</h2>')
    add(
        '<div class="explain">Each keyword played back as a motion: its states run one after '
        "the other, each for the mean duration it had where the keyword occurred, from the "
        "mean starting point of those occurrences (a noise-free rollout; the colours are the "
        "states). Grey: the keyword's occurrences in the recordings, each aligned at its "
        "start. If the coloured path follows the grey bundle, the keyword is a consistent "
        "motion. This is what a robot would perform (<code>keymotion generate</code>)"
        + (
            "; this model performs instead each keyword's most typical recorded occurrence, "
            "drawn in black (<code>perform=exemplar</code>).</div>"
            if learner.perform == "exemplar"
            else ".</div>"
        )
    )
    shown = learner.keywords_[: max(0, max_keywords)]
    if len(learner.keywords_) > len(shown):
        add(
            f'<p class="note">Showing the first {len(shown)} of {len(learner.keywords_)} '
            "keywords (longest first); use <code>--max-keywords</code> for more.</p>"
        )
    p = model.order
    for r, kw in enumerate(shown, start=1):
        motion = learner.motions_[kw]
        occs = learner.occurrences_[kw]
        segs = [data[o.session][o.start - p : o.stop] for o in occs] if data is not None else []
        where = ", ".join(
            f"{names[o.session]} rows {o.start + saved.sessions[o.session].first_row}-"
            f"{o.stop - 1 + saved.sessions[o.session].first_row}"
            for o in occs[:4]
        )
        more = f" and {len(occs) - 4} more" if len(occs) > 4 else ""
        add(f'<h3 id="kw-{letters_key(kw)}">Keyword #{r}: {_e(list(kw))}</h3>')
        if motion.letters != kw:
            add(
                f"<p>Performed as {_e(list(motion.letters))}: what the person typically does "
                "in one go, the most frequent reading of the keyword's joined occurrences "
                "(<code>joined_motions</code>).</p>"
            )
        if motion.exemplar is not None:
            sess, lo, hi = motion.exemplar
            first = saved.sessions[sess].first_row
            add(
                f"<p>The robot performs its most typical occurrence (black), {_e(names[sess])} "
                f"rows {lo + first}-{hi - 1 + first}, {_e(_seconds(hi - lo, rate))}: the one "
                "with the least summed DTW distance to the others "
                "(<code>perform=exemplar</code>).</p>"
            )
        add(
            f"<p>{len(motion.letters)} states, {_e(_seconds(len(motion.trajectory), rate))}; "
            f"durations {_e(motion.durations.tolist())} frames; learned from "
            f"{motion.n_occurrences} occurrence(s): {_e(where)}{_e(more)}.</p>"
        )
        fig = plotting.plot_keyword_motion(
            motion,
            segs,
            n_states=M,
            rate=rate,
            channels=channels,
            units=units,
            title=f"Key motion of keyword #{r} {list(kw)}",
        )
        add(_img(fig, f"key motion of keyword {list(kw)}"))

    # ---------------------------------------------------------------- fit
    add('<h2 id="fit">6. Model fit</h2>')
    add(
        '<div class="explain">Left: the log-likelihood of all recordings after each EM '
        "iteration (iteration 0 is the random start). It must never decrease; if it is still "
        "rising steeply at the end, more iterations (<code>--iters</code>) may help. Below: "
        "how many frames each state lasts once entered, over all recordings. A state that is "
        "never decoded is unused; many very short runs mean the state flickers.</div>"
    )
    if hist.size:
        annealed = int((annealing_schedule(learner.anneal, learner.n_iter) < 1.0).sum())
        if annealed:
            add(
                '<div class="explain">EM was annealed (<code>--anneal '
                f"{learner.anneal:g}</code>): the first {annealed} values (hollow) are those of "
                "the tempered model, whose emission likelihoods count less, so they may fall; "
                "from there on the log-likelihood is the model's own.</div>"
            )
        add(_img(plotting.plot_loglik(hist, annealed=annealed), "EM log-likelihood"))
    selection = _selection(saved.path)
    if selection is not None:
        add(
            '<div class="explain">The number of states was chosen by '
            f"<code>--states auto</code> ({_e(selection['criterion'])}): every candidate was "
            "fitted, and the held-out log-likelihood (each fold of recordings scored by a model "
            "fitted on the others; higher is better) and BIC (lower is better) compared.</div>"
        )
        add(
            _img(
                plotting.plot_state_selection(
                    selection["candidates"],
                    selection["bic"],
                    selection.get("heldout"),
                    selection["best"],
                    selection["criterion"],
                ),
                "number-of-states selection curve",
            )
        )
    if learner.rest_curve_ is not None and len(learner.rest_curve_):
        add(
            '<div class="explain">Where a movement ends: still stretches at least as long as '
            "the chosen rest cut a keyword's occurrences, shorter ones (pauses) are joined "
            "across. The rest was chosen as the one at which each keyword's occurrences are "
            'most alike in length (<code>split_rest="auto"</code>). With bouts, a movement '
            "runs from rest to rest, a rest being a still at least as long as the bouts' own "
            "rest, chosen the same way on the whole movements (orange).</div>"
        )
        add(
            _img(
                plotting.plot_rest_choice(
                    learner.rest_curve_,
                    learner.split_rest_,
                    rate=rate,
                    bout_curve=learner.bout_rest_curve_,
                    bout_chosen=learner.bout_rest_,
                ),
                "rest choice curve",
            )
        )
    add(_img(plotting.plot_durations(learner.documents_, M, rate=rate), "state durations"))
    add(
        "<p>Files in this folder: <code>model.json</code> + <code>model.npz</code> (the model), "
        "<code>keywords.json</code>, <code>documents.json</code>, <code>frames.csv</code> "
        "(state of every frame, -1 where none) and this report. Re-draw it with "
        "<code>keymotion report DIR</code>.</p>"
    )
    body = "\n".join(parts)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>keymotion report: {_e(saved.path.name)}</title><style>{_CSS}</style>"
        f"</head><body><main>\n{body}\n</main></body></html>\n"
    )


def _extractor_text(cfg: object) -> str:
    if isinstance(cfg, ExtractorConfig):
        return f"UB {cfg.ub:g}, MA {cfg.ma}, F_max {cfg.fmax:g}, score_min {cfg.score_min:g}"
    return f"MDL chunking ({cfg})"


def _missing_text(miss: dict[str, Any]) -> str:
    n = int(miss.get("n_missing", 0) or 0)
    if not n:
        return "none"
    gaps = miss.get("gaps", [])
    out = [f"{n} missing"]
    if gaps:
        out.append(f"{len(gaps)} gap(s) interpolated")
    if miss.get("dropped_start"):
        out.append(f"{miss['dropped_start']} frame(s) dropped at the start")
    if miss.get("dropped_end"):
        out.append(f"{miss['dropped_end']} at the end")
    return ", ".join(out)


def _no_data() -> str:
    return (
        '<p class="note">The training recordings are not stored with this model '
        "(no training.npz), so the figures that show data are left out.</p>"
    )


def write_report(
    directory: str | Path,
    out: str | Path | None = None,
    *,
    session: str | int | None = None,
    max_keywords: int = DEFAULT_MAX_KEYWORDS,
) -> Path:
    """Render the report of a model folder to ``out`` (default ``DIR/report.html``).

    Reads ``interaction.json`` from the folder too, if present. Raises
    :class:`keymotion.io.ModelFileError` for a bad folder and
    :class:`keymotion.errors.MissingDependencyError` without matplotlib.
    """
    root = Path(directory)
    saved = load_model(root)
    text = render_report(
        saved,
        interaction=_interaction(saved.path),
        session=session,
        max_keywords=max_keywords,
    )
    path = Path(out) if out is not None else saved.path / "report.html"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path
