"""Figures of what a model learned (matplotlib; the ``plot`` extra).

Every function returns a :class:`matplotlib.figure.Figure` built without
pyplot: nothing is shown, no backend or global style is changed, and figures
are freed when dropped. Save one with ``fig.savefig("states.png")`` or turn it
into PNG bytes with :func:`figure_png`.

The figures follow the paper (Taniguchi et al. 2008):

* :func:`plot_states`: a series with its decoded state strip (Fig. 8);
* :func:`plot_posterior`: posterior probabilities ``W_t^j`` over time (Fig. 10);
* :func:`plot_generated`: the series the SARM generates from the decoded states
  against the original (Fig. 9);
* :func:`plot_keyword_motion`: a keyword's generated motion in 3-D and per
  channel, next to its occurrences in the data (Figs. 11–13);
* :func:`plot_loglik` and :func:`plot_durations`: the EM log-likelihood and
  how long each state lasts.

Matplotlib is imported on first use; without it every function raises
:class:`keymotion.errors.KeymotionError` naming ``pip install "keymotion[plot]"``.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ._types import FloatArray, IntArray
from .documents import Document
from .errors import InvalidInputError, MissingDependencyError
from .motion import KeyMotion, rollout
from .sarm import SarmParams

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = [
    "MissingDependencyError",
    "figure_png",
    "generated_series",
    "plot_durations",
    "plot_generated",
    "plot_keyword_motion",
    "plot_loglik",
    "plot_posterior",
    "plot_states",
    "state_colors",
]

#: Largest number of channel panels drawn per figure; the rest are listed in the title.
MAX_CHANNEL_PANELS = 6


def _mpl() -> Any:
    try:
        import matplotlib
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise MissingDependencyError(
            'plots and reports need matplotlib: pip install "keymotion[plot]".'
        ) from exc
    return matplotlib, Figure


def _figure(width: float, height: float) -> Figure:
    _, Figure = _mpl()
    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def figure_png(fig: Figure, dpi: int = 100) -> bytes:
    """The figure as PNG bytes."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def state_colors(n_states: int) -> list[tuple[float, float, float, float]]:
    """One distinct colour per state (the same in every figure)."""
    matplotlib, _ = _mpl()
    if n_states <= 10:
        cmap = matplotlib.colormaps["tab10"]
        return [cmap(j) for j in range(n_states)]
    if n_states <= 20:
        cmap = matplotlib.colormaps["tab20"]
        return [cmap(j) for j in range(n_states)]
    cmap = matplotlib.colormaps["turbo"]
    return [cmap(j / max(n_states - 1, 1)) for j in range(n_states)]


def _time(n: int, rate: float | None, start: int = 0) -> tuple[FloatArray, str]:
    t = np.arange(start, start + n, dtype=np.float64)
    if rate:
        return t / rate, "time (s)"
    return t, "frame"


def _ylabel(name: str, units: str | None) -> str:
    return f"{name} ({units})" if units else name


def _channel_names(D: int, channels: Sequence[str] | None) -> list[str]:
    if channels is None:
        return [f"ch{k}" for k in range(D)]
    if len(channels) != D:
        raise InvalidInputError(f"{len(channels)} channel names for {D} channels.")
    return list(channels)


def _state_strip(ax: Any, states: IntArray, t: FloatArray, n_states: int) -> Any:
    """One row of colour per frame (the decoded state, -1 blank), numbered where wide enough."""
    _mpl()
    from matplotlib.colors import BoundaryNorm, ListedColormap

    cmap = ListedColormap(state_colors(n_states)).with_extremes(bad="white")
    s = np.asarray(states)
    data = np.ma.masked_less(s.astype(float)[None, :], 0)
    dt = t[1] - t[0] if len(t) > 1 else 1.0
    img = ax.imshow(
        data,
        aspect="auto",
        interpolation="nearest",
        cmap=cmap,
        norm=BoundaryNorm(np.arange(-0.5, n_states + 0.5), n_states),
        extent=(t[0] - dt / 2, t[-1] + dt / 2, 0, 1),
    )
    change = np.flatnonzero(np.diff(s) != 0) + 1
    starts = np.concatenate(([0], change))
    stops = np.concatenate((change, [len(s)]))
    for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
        if s[a] >= 0 and b - a >= 0.012 * len(s):
            ax.text(
                0.5 * (t[a] + t[b - 1]),
                0.5,
                str(int(s[a])),
                ha="center",
                va="center",
                fontsize="x-small",
                color="white",
                fontweight="bold",
            )
    ax.set_yticks([])
    return img


def _keyword_row(ax: Any, spans: Sequence[tuple[int, int, str]], t: FloatArray) -> None:
    """One bar per keyword occurrence, labelled, on its own row under the state strip."""
    dt = t[1] - t[0] if len(t) > 1 else 1.0
    width = t[-1] - t[0] + dt
    for n, (a, b, label) in enumerate(spans):
        x0, x1 = t[a] - dt / 2, t[min(b, len(t)) - 1] + dt / 2
        ax.axvspan(x0, x1, ymin=0.1, ymax=0.9, color=("0.35", "0.6")[n % 2], lw=0)
        if x1 - x0 >= 0.03 * width:
            ax.text(
                0.5 * (x0 + x1),
                0.5,
                label,
                ha="center",
                va="center",
                fontsize="x-small",
                color="white",
                fontweight="bold",
                clip_on=True,
            )
    ax.set_ylim(0, 1)
    ax.set_yticks([])
    ax.set_ylabel("keywords", rotation=0, ha="right", va="center")


def _state_handles(n_states: int) -> list[Any]:
    """Coloured patches naming the states, for a figure legend."""
    from matplotlib.patches import Patch

    colors = state_colors(n_states)
    return [Patch(color=colors[j], label=f"state {j}") for j in range(n_states)]


def _bottom_legend(fig: Any, handles: list[Any]) -> None:
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncol=min(len(handles), 10),
        fontsize="small",
        handlelength=1.5,
        columnspacing=1.2,
    )


def plot_states(
    X: FloatArray,
    states: IntArray,
    *,
    n_states: int | None = None,
    rate: float | None = None,
    channels: Sequence[str] | None = None,
    units: str | None = None,
    spans: Sequence[tuple[int, int, str]] = (),
    title: str | None = None,
) -> Figure:
    """A series and its decoded state strip (paper Fig. 8).

    Parameters
    ----------
    X : ndarray, shape (T, D)
    states : ndarray of int, shape (T,)
        Decoded state per frame; -1 where a frame has none (drawn blank).
    n_states : int, optional
        Number of states (default ``states.max() + 1``), for the colours.
    rate : float, optional
        Frames per second; the time axis is in seconds if given, else frames.
    channels, units : channel names and their units, for the axis labels.
    spans : sequence of (start, stop, label)
        Frame spans (stop exclusive) drawn as labelled bars on a row under the
        state strip, e.g. keyword occurrences.
    title : str, optional
    """
    X = np.asarray(X, dtype=np.float64)
    states = np.asarray(states)
    T, D = X.shape
    if states.shape != (T,):
        raise InvalidInputError(f"states has shape {states.shape}; expected ({T},).")
    M = int(n_states if n_states is not None else max(int(states.max()) + 1, 1))
    names = _channel_names(D, channels)
    t, xlabel = _time(T, rate)
    shown = min(D, MAX_CHANNEL_PANELS)
    rows = [0.5] + ([0.45] if spans else []) + [1.0] * shown
    fig = _figure(11, 1.3 + 1.4 * shown + (0.5 if spans else 0))
    axes = list(fig.subplots(len(rows), 1, sharex=True, gridspec_kw={"height_ratios": rows}))
    _state_strip(axes[0], states, t, M)
    axes[0].set_ylabel("state", rotation=0, ha="right", va="center")
    if spans:
        _keyword_row(axes[1], spans, t)
    colors = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860"]
    for k in range(shown):
        ax = axes[len(rows) - shown + k]
        ax.plot(t, X[:, k], color=colors[k % len(colors)], lw=1.0)
        ax.set_ylabel(_ylabel(names[k], units))
        for a, b, _label in spans:
            # Thin lines where a keyword starts and ends, to read the series against the row.
            ax.axvline(t[a], color="0.55", lw=0.7, ls=":", zorder=0)
            ax.axvline(t[min(b, T) - 1], color="0.55", lw=0.7, ls=":", zorder=0)
        ax.grid(alpha=0.3)
    _bottom_legend(fig, _state_handles(M))
    axes[-1].set_xlabel(xlabel)
    axes[-1].set_xlim(t[0], t[-1])
    extra = f" (first {shown} of {D} channels)" if shown < D else ""
    fig.suptitle((title or "Decoded states (top) and the recorded series") + extra)
    return fig


def plot_posterior(
    W: FloatArray,
    *,
    rate: float | None = None,
    title: str | None = None,
) -> Figure:
    """Posterior state probabilities ``W_t^j = Pr(s_t = j | x_1:T)`` over time (paper Fig. 10).

    Parameters
    ----------
    W : ndarray, shape (T, M)
        Rows sum to 1 (from :meth:`keymotion.SARM.posterior`).
    rate : float, optional
    title : str, optional
    """
    W = np.asarray(W, dtype=np.float64)
    T, M = W.shape
    t, xlabel = _time(T, rate)
    colors = state_colors(M)
    fig = _figure(11, 4.2)
    ax_line, ax_map = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [1.3, 1]})
    for j in range(M):
        ax_line.plot(t, W[:, j], color=colors[j], lw=1.0, label=str(j))
    ax_line.set_ylim(-0.03, 1.03)
    ax_line.set_ylabel("posterior\nprobability")
    ax_line.grid(alpha=0.3)
    ax_line.legend(
        title="state",
        ncol=1 if M <= 12 else 2,
        fontsize="x-small",
        title_fontsize="small",
        loc="center left",
        bbox_to_anchor=(1.005, 0.5),
    )
    dt = t[1] - t[0] if T > 1 else 1.0
    img = ax_map.imshow(
        W.T,
        aspect="auto",
        interpolation="nearest",
        cmap="Greys",
        vmin=0,
        vmax=1,
        origin="lower",
        extent=(t[0] - dt / 2, t[-1] + dt / 2, -0.5, M - 0.5),
    )
    ax_map.set_ylabel("state")
    if M <= 12:
        ax_map.set_yticks(range(M))
    ax_map.set_xlabel(xlabel)
    cb = fig.colorbar(img, ax=ax_map, aspect=10, pad=0.01)
    cb.set_label("probability")
    fig.suptitle(title or "Posterior probability of every state over time")
    return fig


def generated_series(
    params: SarmParams, document: Document, X: FloatArray, *, restart: bool = False
) -> FloatArray:
    """The series the SARM generates from a decoded document (paper Fig. 9).

    A noise-free AR rollout (SPEC M3) that runs each letter's regime for its
    run's duration, starting from the data's ``p`` frames before the first run.
    With ``restart=True`` every run starts again from the data frames just
    before it, which shows how well each regime explains its own run.

    Returns
    -------
    ndarray, shape (p + document.n_frames, D)
        Aligned with ``X[document.starts[0] - p :]``.
    """
    p = params.order
    X = np.asarray(X, dtype=np.float64)
    first = int(document.starts[0])
    if not restart:
        return rollout(params, document.letters, document.durations.tolist(), X[first - p : first])
    out = [X[first - p : first]]
    for a, d, st in zip(
        document.letters, document.durations.tolist(), document.starts.tolist(), strict=True
    ):
        out.append(rollout(params, [a], [d], X[st - p : st])[p:])
    return np.concatenate(out)


def plot_generated(
    X: FloatArray,
    generated: FloatArray,
    *,
    offset: int = 0,
    restarted: FloatArray | None = None,
    states: IntArray | None = None,
    n_states: int | None = None,
    rate: float | None = None,
    channels: Sequence[str] | None = None,
    units: str | None = None,
    title: str | None = None,
) -> Figure:
    """Series generated by the SARM from the decoded states against the original (Fig. 9).

    Parameters
    ----------
    X : ndarray, shape (T, D)
        The original series.
    generated : ndarray, shape (n, D)
        E.g. from :func:`generated_series`; its row 0 is ``X[offset]``.
    offset : int
        Frame of ``X`` where ``generated`` starts.
    restarted : ndarray, shape (n, D), optional
        The rollout restarted from the data at every run
        (``generated_series(..., restart=True)``), drawn dashed.
    states : ndarray of int, shape (T,), optional
        Decoded states, drawn as a strip on top.
    """
    X = np.asarray(X, dtype=np.float64)
    G = np.asarray(generated, dtype=np.float64)
    T, D = X.shape
    names = _channel_names(D, channels)
    t, xlabel = _time(T, rate)
    tg, _ = _time(len(G), rate, start=offset)
    shown = min(D, MAX_CHANNEL_PANELS)
    strip = states is not None
    fig = _figure(11, 1.0 + 1.5 * shown + (0.6 if strip else 0))
    ratios = ([0.4] if strip else []) + [1.0] * shown
    axes = list(
        np.atleast_1d(
            fig.subplots(len(ratios), 1, sharex=True, gridspec_kw={"height_ratios": ratios})
        )
    )
    if strip and states is not None:
        M = int(n_states if n_states is not None else int(np.max(states)) + 1)
        _state_strip(axes[0], np.asarray(states), t, M)
        axes[0].set_ylabel("state", rotation=0, ha="right", va="center")
        axes = axes[1:]
    for k in range(shown):
        ax = axes[k]
        ax.plot(t, X[:, k], color="0.2", lw=1.0, label="recorded")
        ax.plot(tg, G[:, k], color="#d62728", lw=1.2, alpha=0.9, label="generated by the SARM")
        if restarted is not None:
            ax.plot(
                tg,
                np.asarray(restarted)[:, k],
                color="#1f77b4",
                lw=1.0,
                ls="--",
                label="generated, restarted from the data at each run",
            )
        lo, hi = float(X[:, k].min()), float(X[:, k].max())
        pad = 0.5 * (hi - lo + 1e-9)
        ax.set_ylim(lo - pad, hi + pad)  # a diverging rollout must not hide the data
        ax.set_ylabel(_ylabel(names[k], units))
        ax.grid(alpha=0.3)
    fig.legend(handles=axes[0].get_lines(), loc="outside lower center", ncol=3, fontsize="small")
    axes[-1].set_xlabel(xlabel)
    axes[-1].set_xlim(t[0], t[-1])
    extra = f" (first {shown} of {D} channels)" if shown < D else ""
    fig.suptitle((title or "Generated from the decoded states vs recorded") + extra)
    return fig


def plot_keyword_motion(
    motion: KeyMotion,
    occurrences: Sequence[FloatArray] = (),
    *,
    n_states: int | None = None,
    rate: float | None = None,
    channels: Sequence[str] | None = None,
    units: str | None = None,
    title: str | None = None,
) -> Figure:
    """A keyword's generated motion next to its occurrences in the data (paper Figs. 11–13).

    Left: the path in 3-D (the first three channels; 2-D for two channels).
    Right: each channel over time. The generated motion is coloured by the
    state that produces each step; the occurrences are grey, each aligned at
    its start (the frame before its first run, like the motion's start). A
    motion performed as a recorded occurrence (``source="exemplar"``) is drawn
    in black.

    Parameters
    ----------
    motion : KeyMotion
    occurrences : sequence of ndarray, each (n_i, D)
        The data of each occurrence, starting ``p`` frames before its first run.
    """
    traj = np.asarray(motion.trajectory, dtype=np.float64)
    n, D = traj.shape
    names = _channel_names(D, channels)
    M = int(n_states if n_states is not None else max(motion.letters) + 1)
    exemplar = motion.source == "exemplar"
    colors: list[Any] = ["black"] if exemplar else list(state_colors(M))
    if exemplar:  # recorded frames: no state per step
        step_state = np.zeros(n, dtype=np.int64)
    else:
        p = n - int(np.sum(motion.durations))
        step_state = np.concatenate(
            [np.full(p, motion.letters[0])]
            + [np.full(int(d), a) for a, d in zip(motion.letters, motion.durations, strict=True)]
        )
    shown = min(D, MAX_CHANNEL_PANELS)
    three_d = D >= 2
    fig = _figure(11, max(3.6, 1.25 * shown + 0.8))
    grid = fig.add_gridspec(shown, 2 if three_d else 1, width_ratios=[1, 1.3] if three_d else [1])
    if three_d:
        ax3: Any = fig.add_subplot(grid[:, 0], projection="3d" if D >= 3 else None)
        for occ in occurrences:
            o = np.asarray(occ)
            ax3.plot(*[o[:, k] for k in range(min(D, 3))], color="0.7", lw=0.8)
        for i in range(n - 1):
            ax3.plot(
                *[traj[i : i + 2, k] for k in range(min(D, 3))],
                color=colors[int(step_state[i + 1])],
                lw=2.4,
            )
        ax3.plot(*[traj[:1, k] for k in range(min(D, 3))], "ko", ms=5)
        if units:
            _equal_axes(ax3, [traj] + [np.asarray(o) for o in occurrences], min(D, 3))
        ax3.set_xlabel(_ylabel(names[0], units), fontsize="small")
        ax3.set_ylabel(_ylabel(names[1], units), fontsize="small")
        if D >= 3:
            ax3.set_zlabel(_ylabel(names[2], units), fontsize="small")
            ax3.tick_params(labelsize="x-small")
            ax3.set_title("path (black dot: start)", fontsize="small")
        else:
            ax3.set_title("path (black dot: start)", fontsize="small")
            ax3.grid(alpha=0.3)
    first_ax = None
    for k in range(shown):
        ax = fig.add_subplot(grid[k, 1 if three_d else 0], sharex=first_ax)
        first_ax = first_ax or ax
        for occ in occurrences:
            o = np.asarray(occ)
            to, _ = _time(len(o), rate)
            ax.plot(to, o[:, k], color="0.7", lw=0.8)
        tt, xlabel = _time(n, rate)
        for i in range(n - 1):
            ax.plot(tt[i : i + 2], traj[i : i + 2, k], color=colors[int(step_state[i + 1])], lw=2.2)
        ax.set_ylabel(_ylabel(names[k], units), fontsize="small")
        ax.tick_params(labelsize="small")
        ax.grid(alpha=0.3)
        if k < shown - 1:
            ax.tick_params(labelbottom=False)
        else:
            ax.set_xlabel(xlabel.replace("time", "time from start"))
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="0.7", label=f"occurrences in the data ({len(occurrences)})")]
    handles += (
        [Line2D([], [], color="black", lw=2.2, label="performed: its most typical occurrence")]
        if exemplar
        else [
            Line2D([], [], color=colors[a], lw=2.2, label=f"generated, state {a}")
            for a in dict.fromkeys(motion.letters)
        ]
    )
    fig.legend(
        handles=handles, loc="outside lower center", ncol=min(len(handles), 5), fontsize="small"
    )
    fig.suptitle(title or f"Key motion of keyword {list(motion.letters)}")
    return fig


def _equal_axes(ax: Any, paths: list[FloatArray], dims: int) -> None:
    """Same scale on every axis (one unit for all channels), each at least 45% of the widest.

    A true-scale path keeps its shape; the floor keeps a nearly flat axis readable.
    """
    pts = np.concatenate([p[:, :dims] for p in paths if len(p)])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = np.maximum(hi - lo, 0.45 * float(np.max(hi - lo)) + 1e-9)
    mid = 0.5 * (lo + hi)
    setters = [ax.set_xlim, ax.set_ylim] + ([ax.set_zlim] if dims == 3 else [])
    for k, set_lim in enumerate(setters):
        set_lim(mid[k] - 0.55 * span[k], mid[k] + 0.55 * span[k])
    if dims == 3:
        from matplotlib.ticker import MaxNLocator

        ax.set_box_aspect(tuple(span / span.max()))
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(4))
    else:
        ax.set_aspect("equal", adjustable="box")


def plot_loglik(
    history: Sequence[float] | FloatArray, *, title: str | None = None, annealed: int = 0
) -> Figure:
    """EM log-likelihood after the initial M-step (iteration 0) and every iteration.

    ``annealed``: how many first entries are the tempered objective's
    (``SARM(anneal=...)``; :func:`keymotion.sarm.annealing_schedule`). They are
    drawn hollow on a shaded band, and only the rest must never decrease.
    """
    h = np.asarray(history, dtype=np.float64)
    a = min(max(int(annealed), 0), len(h))
    fig = _figure(5.5, 3.4)
    ax = fig.subplots()
    x = np.arange(len(h))
    ax.plot(x[a:], h[a:], "o-", color="#1f77b4")
    if a:
        ax.plot(x[: a + 1], h[: a + 1], "o--", color="#1f77b4", mfc="white", label="annealed")
        ax.axvspan(-0.5, a - 0.5, color="0.92", zorder=0)
        ax.legend(loc="lower right", fontsize="small")
    ax.set_xlabel("EM iteration")
    ax.set_ylabel("log-likelihood")
    ax.grid(alpha=0.3)
    if len(h) <= 20:
        ax.set_xticks(range(len(h)))
    default = (
        "EM log-likelihood (never decreases once annealing ends)"
        if a
        else "EM log-likelihood (must never decrease)"
    )
    ax.set_title(title or default, fontsize="medium")
    return fig


def plot_state_selection(
    candidates: Sequence[int],
    bic: Sequence[float] | FloatArray,
    heldout: Sequence[float] | FloatArray | None,
    best: int,
    criterion: str,
) -> Figure:
    """The curve the number of states was picked from (``keymotion learn --states auto``).

    Held-out log-likelihood per frame (higher is better) on the left axis and
    BIC (lower is better) on the right; the chosen number is marked.
    """
    m = np.asarray(candidates, dtype=np.int64)
    fig = _figure(6.0, 3.4)
    ax = fig.subplots()
    lines = []
    if heldout is not None:
        lines += ax.plot(m, heldout, "o-", color="#1f77b4", label="held-out log-lik / frame")
        ax.set_ylabel("held-out log-likelihood per frame")
    ax2 = ax.twinx() if heldout is not None else ax
    lines += ax2.plot(m, bic, "s--", color="#d62728", label="BIC (training)")
    ax2.set_ylabel("BIC")
    ax.axvline(best, color="0.3", ls=":", lw=1.2)
    ax.set_xlabel("number of states M")
    ax.set_xticks(m)
    ax.grid(alpha=0.3)
    ax.legend(lines, [str(ln.get_label()) for ln in lines], fontsize="small", loc="best")
    ax.set_title(f"Number of states: M = {best} by {criterion}", fontsize="medium")
    return fig


def plot_rest_choice(
    curve: npt.ArrayLike,
    chosen: int,
    *,
    rate: float | None = None,
    bout_curve: npt.ArrayLike | None = None,
    bout_chosen: int | None = None,
) -> Figure:
    """The curve the rest between movements was chosen from (``split_rest="auto"``).

    Parameters
    ----------
    curve : array_like, shape (n_candidates, 2)
        ``KeyMotionLearner.rest_curve_``: each candidate rest in frames and the
        spread of occurrence lengths it gives (lower: more alike).
    chosen : int
        ``split_rest_``, marked on the curve.
    rate : float, optional
        Frames per second; the axis is then in seconds.
    bout_curve : array_like, shape (n_candidates, 3), optional
        ``KeyMotionLearner.bout_rest_curve_`` (candidate, spread of the bouts'
        lengths, number of bouts), drawn beside it, and ``bout_chosen``
        (``bout_rest_``) marked on it.
    """
    c = np.asarray(curve, dtype=np.float64).reshape(-1, 2)
    scale, unit = (1.0 / rate, "s") if rate else (1.0, "frames")
    fig = _figure(6.0, 3.4)
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax = fig.subplots()
    ax.step(c[:, 0] * scale, c[:, 1], where="post", color="#1f77b4", label="occurrences")
    ax.plot(c[:, 0] * scale, c[:, 1], ".", color="#1f77b4", ms=3)
    ax.axvline(chosen * scale, color="0.3", ls=":", lw=1.2)
    if bout_curve is not None and np.asarray(bout_curve).size:
        b = np.asarray(bout_curve, dtype=np.float64).reshape(-1, 3)
        ax.step(b[:, 0] * scale, b[:, 1], where="post", color="#ff7f0e", label="whole movements")
        ax.plot(b[:, 0] * scale, b[:, 1], ".", color="#ff7f0e", ms=3)
        if bout_chosen is not None:
            ax.axvline(bout_chosen * scale, color="#ff7f0e", ls=":", lw=1.2)
        ax.legend(fontsize="small", loc="upper left")
    ax.set_xscale("log")
    # plain numbers at 1, 2 and 5 of each decade: the curve spans one or two decades,
    # where the default labels every minor tick in scientific notation
    ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(f"shortest rest ({unit}): stills this long cut, shorter ones joined across")
    ax.set_ylabel("spread of lengths" if bout_curve is not None else "spread of occurrence lengths")
    ax.grid(alpha=0.3)

    def shown(n: int) -> str:
        return f"{n * scale:.2f} s" if rate else f"{n} frames"

    title = f"Rest between movements: {shown(chosen)} (most alike lengths)"
    if bout_chosen is not None and bout_curve is not None:
        title = f"Rest: {shown(chosen)} cuts occurrences, {shown(bout_chosen)} ends movements"
    ax.set_title(title, fontsize="medium")
    return fig


def plot_durations(
    documents: Sequence[Document],
    n_states: int,
    *,
    rate: float | None = None,
    title: str | None = None,
) -> Figure:
    """Histogram of run durations (how long the model stays in a state) per state."""
    runs: list[list[int]] = [[] for _ in range(n_states)]
    for doc in documents:
        for a, d in zip(doc.letters, doc.durations.tolist(), strict=True):
            runs[a].append(d)
    colors = state_colors(n_states)
    ncols = min(5, n_states)
    nrows = int(np.ceil(n_states / ncols))
    fig = _figure(11, 0.6 + 1.9 * nrows)
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    scale = 1.0 / rate if rate else 1.0
    unit = "s" if rate else "frames"
    longest = max((max(r) for r in runs if r), default=1) * scale
    bins = np.linspace(0, longest * 1.02 + (scale if not rate else 0), 21)
    for j, ax in enumerate(axes):
        if j >= n_states:
            ax.set_visible(False)
            continue
        d = np.asarray(runs[j], dtype=float) * scale
        if d.size:
            ax.hist(d, bins=bins, color=colors[j])
            ax.set_title(
                f"state {j}: {d.size} runs, median {np.median(d):.2g} {unit}", fontsize="small"
            )
        else:
            ax.set_title(f"state {j}: never decoded", fontsize="small")
        ax.tick_params(labelsize="x-small")
        if j % ncols == 0:
            ax.set_ylabel("runs", fontsize="small")
        if j >= n_states - ncols:
            ax.set_xlabel(f"run duration ({unit})", fontsize="small")
    fig.suptitle(title or "How long each state lasts once entered (all training sessions)")
    return fig
