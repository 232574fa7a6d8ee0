"""mocap6 with every recording's (or person's) own version of every state (``adapt_prior``).

    python benchmarks/bench_adapt.py                                   # 20 seeds, 5 strengths
    python benchmarks/bench_adapt.py --group person --strength 20 --seeds 20

Fits ``METHODS["keymotion"]`` (told the 12 behaviours, as in docs/benchmarks.md)
with ``adapt_prior`` set to each ``--strength`` and without it, on the same
seeds. Every sequence is read with its group's version of the states, and
scored as the benchmark does (normalised Hamming distance, lower is better).
``--group recording`` gives every sequence its own version; ``--group person``
one per CMU subject (13 or 14, from the sequence names), which the method is
not told in the benchmark table. Prints one Markdown row per strength: mean ±
sd over seeds, on how many seeds it beats the shared model, and how many
behaviours a fit splits by person on average (``diagnose_mocap6.py``).
docs/demo.md, "Each recording's own version of the states".
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from diagnose_mocap6 import N_INIT, restarts
from keymotion.realdata import LabelledDataset, load_mocap6


def score(
    data: LabelledDataset, seed: int, strength: float | None, group: str
) -> tuple[float, int]:
    """Hamming distance and the number of behaviours split by person of the method's fit.

    The restart the method keeps (the highest log-likelihood of its ``n_init=3``),
    from :func:`diagnose_mocap6.restarts`.
    """
    kept = max(restarts(data, seed, N_INIT, strength, group), key=lambda r: r["loglik"])
    return kept["hamming"], len(kept["split"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strength", type=float, nargs="+", default=[5, 10, 20, 50, 100],
                        help="adapt_prior values, in frames")  # fmt: skip
    parser.add_argument("--group", choices=["recording", "person"], default="recording")
    parser.add_argument("--seeds", type=int, default=20, help="seeds 0 .. N-1")
    parser.add_argument("--data-root", type=Path, default=None, help="folder holding mocap6/")
    args = parser.parse_args(argv)
    if args.seeds < 2:
        parser.error("--seeds must be at least 2 (the table gives a standard deviation)")
    data = load_mocap6(None if args.data_root is None else args.data_root / "mocap6")
    t0 = time.perf_counter()
    seeds = range(args.seeds)
    shared = np.array([score(data, s, None, args.group) for s in seeds])
    print(f"mocap6, seeds 0-{args.seeds - 1}, one version per {args.group}\n")
    print(
        "| adapt_prior (frames) | Hamming | better / worse than shared (seeds) | split by person |"
    )
    print("|---|---|---|---|")
    h0 = shared[:, 0]
    print(f"| none (shared states) | {h0.mean():.3f} ± {h0.std(ddof=1):.3f} | – | "
          f"{shared[:, 1].mean():.2f} |")  # fmt: skip
    for strength in args.strength:
        rows = np.array([score(data, s, strength, args.group) for s in seeds])
        h = rows[:, 0]
        print(
            f"| {strength:g} | {h.mean():.3f} ± {h.std(ddof=1):.3f} | "
            f"{int((h < h0).sum())} / {int((h > h0).sum())} | {rows[:, 1].mean():.2f} |"
        )
    print(f"\n({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
