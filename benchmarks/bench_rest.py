"""What choosing the rest between movements costs (``split_rest="auto"``).

    python benchmarks/bench_rest.py            # 21 and 84 tutor sessions
    python benchmarks/bench_rest.py --sizes 7 14 28 56
    python benchmarks/bench_rest.py --figure docs/figures/rest_choice_demo.png
    python benchmarks/bench_rest.py --bout-figure docs/figures/rest_choice_slower.png

For every size (sessions per topic of the simulated tutor, held-out vocabulary,
seed 0; three topics, so 3 x N sessions of 20 s at 25 Hz): fit
``METHODS["keymotion-positions"]`` once without the choice, then time
:func:`keymotion.rests.choose_rest` on its keywords (best of 3), and print
the number of occurrences, the number of candidate rests and the seconds.
The choice recomputes every keyword's occurrences once per candidate, so it
grows with occurrences times candidates; the candidates are bounded by the
distinct still-run lengths and gaps, so by the sessions' length. It also
times :func:`keymotion.rests.choose_bout_rest` (the bouts' own rest) on the
same occurrences from the speed's window up (best of 3).

``--bout-figure PATH`` draws both curves for a person who pauses long inside
a motion (pauses 0.2-0.8 s, rests 1-4 s; held-out vocabulary, seed 1), where
the occurrences' curve is flat and the bouts' is not.

``--figure PATH`` also draws the curve ``keymotion demo`` (seed 0) chooses its
rest from, as its report.html does (needs the ``plot`` extra).

``--noise-figure PATH`` draws the hand's speed over two beckons and the rest
between them (held-out vocabulary, seed 8, session 1, frames 165-300: a rest
that a keyword's occurrence ran over), with the still threshold of that
stretch (5 % of its peak speed) and the still runs of 17 frames or more (that
seed's rest) without and with the hysteresis of
:data:`keymotion.movement.STILL_HYSTERESIS`.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from keymotion import movement
from keymotion.movement import POSITION_TRIM, inner_stills, movement_speed
from keymotion.pipeline import KeyMotionLearner
from keymotion.rests import choose_bout_rest, choose_rest
from keymotion.tutor import SimulatedTutor, held_out_vocabulary


def demo_figure(path: Path) -> None:
    """The rest-choice curve of ``keymotion demo``'s learner (seed 0, paper vocabulary)."""
    from keymotion import plotting

    tutor = SimulatedTutor()  # the demo records its sessions first, with the seed's generator
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(0))]
    learner = KeyMotionLearner.from_method("keymotion-positions", random_state=0).fit(sessions)
    fig = plotting.plot_rest_choice(learner.rest_curve_, learner.split_rest_, rate=tutor.rate)
    path.write_bytes(plotting.figure_png(fig))
    n = len(learner.rest_curve_)
    print(f"wrote {path}: rest {learner.split_rest_} frames, the best of {n} candidates")


def bout_figure(path: Path) -> None:
    """Both rest curves of a slower person's held-out learner (seed 1)."""
    from keymotion import plotting

    tutor = SimulatedTutor(held_out_vocabulary(), dwell_s=(0.2, 0.8), rest_s=(1.0, 4.0))
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(1))]
    learner = KeyMotionLearner.from_method("keymotion-positions", random_state=1).fit(sessions)
    fig = plotting.plot_rest_choice(
        learner.rest_curve_,
        learner.split_rest_,
        rate=tutor.rate,
        bout_curve=learner.bout_rest_curve_,
        bout_chosen=learner.bout_rest_,
    )
    path.write_bytes(plotting.figure_png(fig))
    print(f"wrote {path}: cut at {learner.split_rest_} frames, bouts end at {learner.bout_rest_}")


def noise_figure(path: Path) -> None:
    """A rest that tremor breaks without hysteresis and that stays one with it."""
    from unittest import mock

    from keymotion import plotting

    tutor = SimulatedTutor(held_out_vocabulary())
    X = tutor.record_sessions(np.random.default_rng(8))[1].X
    a, b, rest = 165, 300, 17
    speed = movement_speed(X)[a:b] * tutor.rate / 1000.0  # m/s
    threshold = POSITION_TRIM * speed.max()
    t = np.arange(a, b) / tutor.rate
    fig = plotting._figure(7.0, 3.2)
    ax = fig.subplots()
    ax.plot(t, speed, color="black", lw=1.0, label="hand speed")
    ax.axhline(threshold, color="tab:blue", lw=0.8, ls="--", label="still below 5 % of the peak")
    ax.axhline(
        movement.STILL_HYSTERESIS * threshold, color="tab:red", lw=0.8, ls=":",
        label=f"moving again at {movement.STILL_HYSTERESIS:g} x that (hysteresis)",
    )  # fmt: skip
    rows = (
        (-0.02, 1.0, "tab:blue", "without"),
        (-0.05, movement.STILL_HYSTERESIS, "tab:red", "with"),
    )
    for y, factor, color, name in rows:
        with mock.patch.object(movement, "STILL_HYSTERESIS", factor):
            stills = inner_stills(speed, 0, len(speed), POSITION_TRIM)
        runs = [(p, q) for p, q in stills if q - p >= rest]
        for p, q in runs:
            ax.plot([t[p], t[q - 1]], [y * speed.max()] * 2, color=color, lw=4)
        ax.text(t[0], y * speed.max(), f"rests {name} hysteresis: {len(runs)}", color=color,
                va="center", fontsize=8)  # fmt: skip
    ax.set_xlabel("time (s)")
    ax.set_ylabel("speed (m/s)")
    ax.set_ylim(-0.07 * speed.max(), 0.35 * speed.max())
    ax.set_xlim(t[0] - 0.6, t[-1])
    ax.set_title(f"Two beckons and the rest between them: rests of {rest} frames or more")
    ax.legend(loc="upper left", fontsize=8)
    path.write_bytes(plotting.figure_png(fig))
    print(f"wrote {path}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[7, 28])
    parser.add_argument("--figure", type=Path, help="also draw the demo's rest-choice curve")
    parser.add_argument(
        "--noise-figure", type=Path, help="also draw a rest with and without hysteresis"
    )
    parser.add_argument("--bout-figure", type=Path, help="also draw a slower person's curves")
    args = parser.parse_args(argv)
    if args.figure is not None:
        demo_figure(args.figure)
    if args.bout_figure is not None:
        bout_figure(args.bout_figure)
    if args.noise_figure is not None:
        noise_figure(args.noise_figure)
        return 0
    tutor = SimulatedTutor(held_out_vocabulary())
    print(
        "| sessions | occurrences | candidates | choose_rest (s) | bout candidates "
        "| choose_bout_rest (s) | fit without them (s) |"
    )
    print("|---|---|---|---|---|---|---|")
    for n in args.sizes:
        sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(0), n_per_topic=n)]
        t0 = time.perf_counter()
        learner = KeyMotionLearner.from_method(
            "keymotion-positions", random_state=0, split_rest=0, bouts=False
        )
        learner.fit(sessions)
        fit_s = time.perf_counter() - t0
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            _, curve = choose_rest(
                learner.extraction_, learner.documents_, sessions, float(learner.trim),
                learner.trim_window, learner.variants_,
            )  # fmt: skip
            times.append(time.perf_counter() - t0)
        speeds = [movement_speed(X, learner.trim_window) for X in sessions]
        bout_times = []
        for _ in range(3):
            t0 = time.perf_counter()
            _, bout_curve = choose_bout_rest(
                learner.occurrences_, speeds, float(learner.trim), learner.trim_window
            )
            bout_times.append(time.perf_counter() - t0)
        n_occ = sum(len(v) for v in learner.occurrences_.values())
        print(
            f"| {len(sessions)} | {n_occ} | {len(curve)} | {min(times):.2f} | {len(bout_curve)} "
            f"| {min(bout_times):.2f} | {fit_s:.1f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
