"""How still is a resting hand, and how long are a person's pauses and rests?

    python benchmarks/diagnose_stills.py                     # all three tables, seeds 0-19
    python benchmarks/diagnose_stills.py --table gate --first-seed 100 --seeds 40
    python benchmarks/diagnose_stills.py --table histogram --vocabulary fourth --seed 11
    python benchmarks/diagnose_stills.py --table cut-gap --seeds 10
    python benchmarks/diagnose_stills.py --table histogram --figure docs/figures/still_gaps.png

The figures of docs/demo.md's sections "Rests in the noise" and "Pauses and
rests apart", from the simulated tutor's recordings alone (no learning):

- ``ratio``: the quietest tenth of a session (its 10th percentile of speed)
  over 5 % of its fast movements (its 99th percentile), median over the
  sessions of one seed, per person and vocabulary. Above 1 the 5 % rule of the
  trim sees no rest through the noise.
- ``gate``: over the seeds, in how many :func:`keymotion.occurrences.trim_floor`
  is not 0 (the trim cuts rest letters at the noise floor), and the largest
  ratio, per person and vocabulary.
- ``gap``: :func:`keymotion.rests.still_gap`, the still that separates
  pauses from rests, median (range) over the seeds: the bouts' shortest rest
  (``REST_FROM_STILLS``, over every still).
- ``cut-gap``: the same over the stills no shorter than the speed's window
  (``still_gap(shortest=5)``): the cut's longest rest (``CUT_WITHIN_GAP``).
- ``histogram``: the durations of one seed's still runs (between two
  movements, still at 5 % of the session's 99th percentile), binned in frames.

With ``--figure PATH`` it also draws those durations for ``--seed``, the
default and the slower person, the paper and the fourth vocabulary, with both
gaps marked (docs/demo.md, "No cut across a rest").
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from keymotion.movement import _runs, movement_speed, still_frames
from keymotion.occurrences import trim_floor
from keymotion.rests import still_gap
from keymotion.tutor import VOCABULARIES, SimulatedTutor

PERSONS = {
    "default": {},
    "slower": {"dwell_s": (0.2, 0.8), "rest_s": (1.0, 4.0)},
    "2 mm": {"noise_mm": 2.0},
    "3 mm": {"noise_mm": 3.0},
    "4 mm": {"noise_mm": 4.0},
    "5 mm": {"noise_mm": 5.0},
}
TRIM = 0.05  # keymotion-positions' trim
WINDOW = 5  # and its trim_window
BINS = [1, 3, 5, 8, 12, 16, 20, 25, 32, 40, 50, 64, 80, 100, 200]


def session_speeds(vocabulary: str, person: dict, seed: int) -> list[np.ndarray]:
    """Every session's speed, as ``run_experiment(seed=seed)`` records them."""
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary](), **person)
    recordings = tutor.record_sessions(np.random.default_rng(seed))
    return [movement_speed(r.X, WINDOW) for r in recordings]


def ratio(v: np.ndarray) -> float:
    return float(np.percentile(v, 10) / (TRIM * np.percentile(v, 99)))


def still_durations(v: np.ndarray) -> np.ndarray:
    runs = _runs(still_frames(v, TRIM * np.percentile(v, 99)))
    inner = runs[(runs[:, 0] > 0) & (runs[:, 1] < v.size)]
    return inner[:, 1] - inner[:, 0]


def draw(path: Path, seed: int) -> None:
    """Still durations of one seed per person and vocabulary, both gaps marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    persons, vocabularies = ("default", "slower"), ("paper", "fourth")
    fig, axes = plt.subplots(2, 2, figsize=(9, 5.5), sharex=True, constrained_layout=True)
    edges = np.geomspace(1, 200, 31)
    for row, name in zip(axes, persons, strict=True):
        for ax, vocabulary in zip(row, vocabularies, strict=True):
            speeds = session_speeds(vocabulary, PERSONS[name], seed)
            durations = np.concatenate([still_durations(v) for v in speeds])
            ax.hist(durations, bins=edges, color="0.6")
            floor = trim_floor(speeds, TRIM)
            every, windowed = still_gap(speeds, TRIM, floor), still_gap(speeds, TRIM, floor, WINDOW)
            ax.axvline(every, color="tab:orange", ls="--", label=f"over every still: {every}")
            label = f"over stills >= {WINDOW} frames: {windowed}"
            ax.axvline(windowed, color="tab:blue", label=label)
            ax.set_xscale("log")
            ax.set_title(f"{name} person, {vocabulary} vocabulary", fontsize=10)
            ax.legend(fontsize=8, title="gap (frames)", title_fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("still run between two movements (frames at 25 Hz)")
    for ax in axes[:, 0]:
        ax.set_ylabel("runs")
    fig.suptitle(f"Turning points, pauses and rests (seed {seed}, 21 sessions each)", fontsize=11)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--table", choices=["ratio", "gate", "gap", "cut-gap", "histogram"], action="append"
    )
    parser.add_argument("--seeds", type=int, default=20, help="seeds for gate and gap")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--seed", type=int, default=0, help="the seed of ratio and histogram")
    parser.add_argument("--vocabulary", choices=list(VOCABULARIES), default="fourth")
    parser.add_argument("--person", choices=list(PERSONS), default="slower")
    parser.add_argument("--figure", type=Path, help="also draw the still durations here")
    args = parser.parse_args(argv)
    if args.figure is not None:
        draw(args.figure, args.seed)
    tables = args.table or ["ratio", "gate", "gap", "cut-gap"]
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    header = "| person | " + " | ".join(VOCABULARIES) + " |\n|---|" + "---|" * len(VOCABULARIES)
    for table in tables:
        print(f"\n{table}\n")
        if table == "histogram":
            v = [session_speeds(args.vocabulary, PERSONS[args.person], args.seed)]
            counts, _ = np.histogram(np.concatenate([still_durations(s) for s in v[0]]), BINS)
            labels = [f"{a}–{b - 1}" for a, b in zip(BINS[:-1], BINS[1:], strict=True)]
            print("| frames | " + " | ".join(labels) + " |")
            print("|---|" + "---|" * len(labels))
            print("| runs | " + " | ".join(str(c) for c in counts) + " |")
            continue
        print(header)
        for name, person in PERSONS.items():
            cells = []
            for vocabulary in VOCABULARIES:
                if table == "ratio":
                    speeds = session_speeds(vocabulary, person, args.seed)
                    cells.append(f"{np.median([ratio(v) for v in speeds]):.2f}")
                    continue
                per_seed = [session_speeds(vocabulary, person, s) for s in seeds]
                if table == "gate":
                    on = sum(trim_floor(sp, TRIM) > 0 for sp in per_seed)
                    top = max(np.median([ratio(v) for v in sp]) for sp in per_seed)
                    cells.append(f"{on}/{len(per_seed)}, ratio ≤ {top:.2f}")
                else:
                    shortest = WINDOW if table == "cut-gap" else 1
                    gaps = [still_gap(sp, TRIM, trim_floor(sp, TRIM), shortest) for sp in per_seed]
                    cells.append(f"{int(np.median(gaps))} ({min(gaps)}–{max(gaps)})")
            print(f"| {name} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
