"""Annealed EM on a synthetic two-person case: does mocap6's gain carry over?

    python benchmarks/bench_anneal.py                       # 10 seeds, two person shifts
    python benchmarks/bench_anneal.py --seeds 12 --shift 3 --spread 0.1

On mocap6, per-person versions of the states (``adapt_prior``) with 10 restarts
kept by likelihood segment much better when EM is annealed (``anneal=0.1``;
docs/demo.md, "Annealing"). That was found on mocap6. This checks a case it was
not found on: six AR regimes (each an attractor with rotation-like dynamics, as
:func:`keymotion.datasets.make_switching_ar`) performed by two people in three
4-channel sessions each. The second person performs every regime around an
attractor shifted by ``--shift`` times a standard normal vector, with dynamics
perturbed by ``--spread`` times a standard normal matrix and 1.5 times the
noise. Every seed draws new regimes and people.

For every setting (``--shift``, ``--spread``) and seed it fits
``METHODS["keymotion"]``'s SARM told the 6 regimes, with shared states (3
restarts) and with one version per person (``adapt_prior`` 20, 10 restarts kept
by likelihood, told who is who), each plainly and annealed from ``--anneal``.
Scored as docs/benchmarks.md (normalised Hamming distance, lower is better).
Prints one Markdown row per setting: mean ± sd over seeds.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from keymotion.evaluate import (
    ADAPT_PRIOR,
    PERSON_RESTARTS,
    SegmentUnit,
    _keymotion_method_segment,
    _score_segment,
)

N_REGIMES = 6
N_CHANNELS = 4
SESSIONS_PER_PERSON = 3
FRAMES = 400
RATE = 10.0  # Hz: the method's 0.5 s shortest state is 5 frames
MEAN_DURATION = 40  # frames in one regime, on average


def two_people(
    rng: np.random.Generator, shift: float, spread: float
) -> tuple[list[np.ndarray], list[np.ndarray], list[int]]:
    """Sessions, true regimes and the person (0 or 1) of each session."""
    mus = rng.normal(0.0, 10.0, (N_REGIMES, N_CHANNELS))
    dynamics = []
    for _ in range(N_REGIMES):
        rotation, _ = np.linalg.qr(rng.normal(size=(N_CHANNELS, N_CHANNELS)))
        dynamics.append(rng.uniform(0.85, 0.97) * rotation)
    sessions, states, people = [], [], []
    for person in range(2):
        centre = mus + person * shift * rng.normal(size=mus.shape)
        R = [D + person * spread * rng.normal(size=D.shape) for D in dynamics]
        R = [D / max(1.0, np.abs(np.linalg.eigvals(D)).max() / 0.97) for D in R]  # stable
        noise = 0.3 * (1.0 + 0.5 * person)
        for _ in range(SESSIONS_PER_PERSON):
            z = np.empty(FRAMES, dtype=np.int64)
            X = np.empty((FRAMES, N_CHANNELS))
            z[0] = rng.integers(N_REGIMES)
            X[0] = centre[z[0]]
            for t in range(1, FRAMES):
                stay = rng.random() < 1.0 - 1.0 / MEAN_DURATION
                z[t] = z[t - 1] if stay else rng.integers(N_REGIMES)
                j = z[t]
                X[t] = centre[j] + R[j] @ (X[t - 1] - centre[j]) + rng.normal(0, noise, N_CHANNELS)
            sessions.append(X)
            states.append(z)
            people.append(person)
    return sessions, states, people


def scores(seed: int, shift: float, spread: float, anneal: float) -> list[float]:
    """Hamming of shared, shared annealed, per person, per person annealed."""
    sessions, states, people = two_people(np.random.default_rng(seed), shift, spread)
    unit = SegmentUnit(
        "two-people", sessions, states, N_REGIMES, [1] * len(sessions), rate=RATE, people=people
    )
    person = dict(adapt_prior=ADAPT_PRIOR, n_init=PERSON_RESTARTS)
    runs = [
        (None, {}),
        (None, {"anneal": anneal}),
        (people, person),
        (people, {**person, "anneal": anneal}),
    ]
    return [
        _score_segment(unit, _keymotion_method_segment(unit, seed, who, **kw), 5)["hamming"]
        for who, kw in runs
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0 .. N-1")
    parser.add_argument("--shift", type=float, nargs="+", default=[3.0, 6.0])
    parser.add_argument("--spread", type=float, nargs="+", default=[0.1, 0.2])
    parser.add_argument("--anneal", type=float, default=0.1, help="starting inverse temperature")
    args = parser.parse_args(argv)
    if len(args.shift) != len(args.spread):
        parser.error("give as many --spread values as --shift values (one setting each)")
    if args.seeds < 2:
        parser.error("--seeds must be at least 2 (the table gives a standard deviation)")
    t0 = time.perf_counter()
    seeds = f"seeds 0-{args.seeds - 1}"
    print(f"Two people, {N_REGIMES} regimes, {seeds}, annealed from {args.anneal:g}\n")
    print("| shift, spread | shared | shared, annealed | per person | per person, annealed |")
    print("|---|---|---|---|---|")
    for shift, spread in zip(args.shift, args.spread, strict=True):
        r = np.array([scores(s, shift, spread, args.anneal) for s in range(args.seeds)])
        cells = " | ".join(
            f"{m:.3f} ± {sd:.3f}" for m, sd in zip(r.mean(0), r.std(0, ddof=1), strict=True)
        )
        print(f"| {shift:g}, {spread:g} | {cells} |", flush=True)
    print(f"\n({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
