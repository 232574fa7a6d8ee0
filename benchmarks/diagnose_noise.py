"""Which states hold each planted motion and the rest, with sensor noise (issue 6, item 1).

    python benchmarks/diagnose_noise.py                         # sixth vocabulary, 4 mm, seed 6
    python benchmarks/diagnose_noise.py --noise-mm 1 --seed 6   # the same seed, default noise
    python benchmarks/diagnose_noise.py --vocabulary held-out --noise-mm 5 --seed 9
    python benchmarks/diagnose_noise.py --vocabulary paper --noise-mm 0 --seed 13 --noise-floor auto
    python benchmarks/diagnose_noise.py --vocabulary docs/vocabularies/small-quick.toml \\
        --noise-mm 3 --seed 3 --noise-floor auto
    python benchmarks/diagnose_noise.py --vocabulary fourth --noise-mm 3 --seed 0 \\
        --noise-floor auto --rest-anchor 25   # the states relative to the rest posture

Fits ``keymotion demo``'s learner (``METHODS["keymotion-positions"]``) to the
simulated person's 21 sessions and prints, for one vocabulary, noise level and
seed:

- every state's frames per planted motion and at rest (the tutor's labels,
  decoded as the learner decodes), whether it is a rest letter
  (:func:`keymotion.occurrences.rest_letters`), the moduli of its AR matrix's
  eigenvalues and the standard deviations of its noise;
- the commonest spellings of every meaningful motion's planted repetitions
  (its frames' states, repeats collapsed), and the learner's key motions.

An AR state of hand positions ``x_t = A x_{t-1} + b + e`` with ``A`` near the
identity moves the hand by ``b`` per frame wherever it is; with eigenvalues
well below 1 it pulls the hand towards the fixed point ``(I - A)^{-1} b``, a
posture. With white sensor noise on ``x_{t-1}`` the least-squares ``A`` of a
resting hand shrinks towards 0 (regression dilution), so a rest becomes a
state per place the hand rests at, and a motion that starts and ends at rest
is spelled once per rest state (docs/demo.md, "Why sensor noise breaks the
rock").
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from bench_demo import simulated_person, vocabulary_option  # sibling script, on sys.path
from keymotion import KeyMotionLearner
from keymotion.movement import movement_speed
from keymotion.occurrences import rest_letters
from keymotion.pipeline import method_settings


def spelling(states: np.ndarray) -> tuple[int, ...]:
    """States with repeats collapsed."""
    keep = np.r_[True, states[1:] != states[:-1]]
    return tuple(int(s) for s in states[keep])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--vocabulary",
        type=vocabulary_option,
        default="sixth",
        help="a name, or a file of gestures",
    )
    parser.add_argument("--noise-mm", type=float, default=4.0)
    parser.add_argument("--seed", type=int, default=6)
    parser.add_argument("--spellings", type=int, default=6, help="commonest spellings shown")
    parser.add_argument(
        "--noise-floor", default=None, help="the learner's noise_floor: 'auto' or a number (mm)"
    )
    parser.add_argument(
        "--rest-anchor", type=int, default=None, help="the learner's rest_anchor (frames)"
    )
    args = parser.parse_args(argv)

    tutor = simulated_person(args.vocabulary, {"noise_mm": args.noise_mm})
    recordings = tutor.record_sessions(
        np.random.default_rng(args.seed), n_per_topic=7, duration_s=20.0
    )
    sessions = [r.X for r in recordings]
    floor = args.noise_floor
    floor = float(floor) if floor not in (None, "auto") else floor
    learner = KeyMotionLearner(
        **method_settings("keymotion-positions", noise_floor=floor),
        rest_anchor=args.rest_anchor,
        random_state=args.seed,
    ).fit(sessions)
    model, names = learner.model_, recordings[0].names
    decoded = [model.decode(X, algorithm=learner.decode) for X in sessions]
    speeds = [movement_speed(X, learner.trim_window) for X in sessions]
    rest = set(rest_letters(learner.documents_, speeds))

    counts = np.zeros((model.n_states, len(names) + 1), dtype=np.int64)
    for states, rec in zip(decoded, recordings, strict=True):
        labels = np.asarray(rec.labels)
        np.add.at(counts, (states, np.where(labels >= 0, labels, len(names))), 1)
    shown = "" if learner.noise_floor_ is None else f", noise floor {learner.noise_floor_:.2f}"
    print(
        f"{args.vocabulary} vocabulary, {args.noise_mm:g} mm of sensor noise, seed {args.seed}"
        f"{shown}\n"
    )
    columns = [*names, "at rest", "rest letter", "moduli of eig(A)", "noise sd"]
    print("| state | " + " | ".join(columns) + " |")
    print("|---" * (len(names) + 5) + "|")
    for j in range(model.n_states):
        A = model.params_.A[j][:, : model.params_.n_channels]
        eig = np.sort(np.abs(np.linalg.eigvals(A)))
        sd = np.sqrt(np.diag(model.params_.Q[j]))
        print(
            f"| {j} | "
            + " | ".join(str(c) for c in counts[j])
            + f" | {'yes' if j in rest else ''} | {' '.join(f'{e:.2f}' for e in eig)} | "
            + " ".join(f"{s:.1f}" for s in sd)
            + " |"
        )
    print()
    for name in tutor.vocabulary.meaningful_names:
        spelled = Counter(
            spelling(states[a:b])
            for states, rec in zip(decoded, recordings, strict=True)
            for gesture, a, b in rec.spans
            if gesture == name
        )
        common = ", ".join(
            f"`{' '.join(map(str, s))}` ({n})" for s, n in spelled.most_common(args.spellings)
        )
        print(f"- {name}: {sum(spelled.values())} repetitions, {len(spelled)} spellings: {common}")
    print(
        "- key motions: "
        + ", ".join(
            f"`{' '.join(map(str, kw))}` ({len(learner.occurrences_[kw])} occurrences)"
            for kw in learner.keywords_
        )
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
