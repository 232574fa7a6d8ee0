"""Two rows of bench_demo.py's per-seed JSON compared seed by seed (motif-set F1).

    python benchmarks/paired_rows.py docs/demo_held-out.json docs/demo_fifth.json
    python benchmarks/paired_rows.py docs/demo_*.json --before floor
    python benchmarks/paired_rows.py /tmp/slow/demo_*.json --a "SETTING" --b "SETTING"
    python benchmarks/paired_rows.py docs/demo_*.json --before split

For every file: the mean F1 of row ``--a`` and of row ``--b`` over the seeds
both ran, the mean paired difference a - b with its standard error, and how
many seeds are more than 0.02 higher and lower. By default ``a`` is the main
row and ``b`` the row of the method before the latest change, the noise floor
under the states (``noise-floor``: ``noise_floor=None``; docs/demo.md, "A noise
floor under the states"); ``--before`` names another row (``practice``: the
robot performs without practice, ``both``: neither, ``split``: key motions of
two shapes kept one, ``bout-rest``: bouts
that choose their own rest, ``bouts``: no bouts, ``merge``: bouts without the
merge, ``chained``: spelling groups by chains, ``floor``: the rest floor);
``--a`` and ``--b`` name any two rows. Beside F1: in how many seeds
each row's filter kept exactly the meaningful key motions and both motions,
and its key motions per seed.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from bench_demo import SETTINGS  # sibling script, on sys.path

MAIN = next(k for k in SETTINGS if k.startswith("keymotion ("))
#: ``--before`` -> a phrase of the row of the method before that change.
BEFORE = {
    "split": "key motions of two shapes kept one",
    "bout-rest": "bouts end at rests as long as the cut's",
    "bouts": "occurrences not extended to their movement",
    "merge": "every keyword its own key motion",
    "chained": "spellings grouped by chains of links",
    "floor": "a rest chosen from 2 frames up",
    "hysteresis": "(no hysteresis",
    "exemplar": "occurrences as recorded, not of their shapes",
    "noise-floor": "no noise floor under the SARM's states",
    "practice": "without practice (practice=0",
    "both": "neither the noise floor nor practice",
    "average": "the recorded medoid performed and practised with gain 1",
    "align": "occurrences aligned to each key motion's trajectory (align=True",
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", type=Path, nargs="+")
    parser.add_argument("--a", default=MAIN, help="setting name (default: the main row)")
    parser.add_argument("--b", help="setting name (default: the row of --before)")
    parser.add_argument(
        "--before", choices=tuple(BEFORE), default="noise-floor", help="which change --b is before"
    )
    args = parser.parse_args(argv)
    if args.b is None:
        args.b = next(k for k in SETTINGS if BEFORE[args.before] in k)
    print(
        "| file | a | b | a - b (mean ± se) | seeds higher / lower | exact a / b | both a / b "
        "| key motions a / b |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for path in args.files:
        runs = {
            r["setting"]: {x["seed"]: x for x in r["runs"]} for r in json.loads(path.read_text())
        }
        rows = {k: {s: x["motif_f1"] for s, x in v.items()} for k, v in runs.items()}
        missing = [s for s in (args.a, args.b) if s not in rows]
        if missing:
            raise SystemExit(f"{path} has no setting {missing[0]!r}")
        seeds = sorted(set(rows[args.a]) & set(rows[args.b]))
        a = np.array([rows[args.a][s] for s in seeds])
        b = np.array([rows[args.b][s] for s in seeds])
        d = a - b
        se = d.std(ddof=1) / np.sqrt(d.size) if d.size > 1 else 0.0
        exact, both = (
            [sum(bool(runs[n][s][key]) for s in seeds) for n in (args.a, args.b)]
            for key in ("exact", "all_motions_kept")
        )
        per_seed = [np.mean([runs[n][s]["n_keywords"] for s in seeds]) for n in (args.a, args.b)]
        print(
            f"| {path} | {a.mean():.3f} | {b.mean():.3f} | {d.mean():+.3f} ± {se:.3f} | "
            f"{int((d > 0.02).sum())} / {int((d < -0.02).sum())} | "
            f"{exact[0]} / {exact[1]} | {both[0]} / {both[1]} | "
            f"{per_seed[0]:.1f} / {per_seed[1]:.1f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
