"""Both motions kept and the filter exact, per simulated person, for several rows.

    python benchmarks/persons_table.py "default (1 mm)=docs" "0 mm=/tmp/p/0mm" \\
        "fresh seeds 100-139=/tmp/p/fresh" --before both --rows practice noise-floor

Every ``NAME=DIR`` is a person (or seed set) whose ``DIR/demo_*.json`` hold
bench_demo.py's runs of the vocabularies (``--vocabulary``, the first six by
default; ``--out DIR`` with that person's options). For the row of the method
before (``--before``, as in paired_rows.py), each row of ``--rows``
(paired_rows.py's names of the rows of the method before one change, i.e. the
default without it) and the main row, it prints in how many runs both
meaningful motions were kept, the filter's exact runs for the row before and
the main row, and the sixth vocabulary's both-kept count, with a last line over
all persons. Nothing is typed by hand (docs/demo.md, "The robot practises").

With ``--f1`` it prints instead, per person, the mean motif-set F1 of every
vocabulary for the row before and the main row, and the runs exact and with
both motions kept, summed, and over all persons in how many runs F1 rose or fell
by more than 0.02 (docs/demo.md, "The exemplar averaged"):

    python benchmarks/persons_table.py --f1 --before average "default=docs" \\
        "slower=/tmp/p/slower" --vocabulary paper alternative held-out fourth fifth \\
        sixth seventh small-quick
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from bench_demo import SETTINGS  # sibling scripts, on sys.path
from demo_summary import VOCABULARIES
from paired_rows import BEFORE, MAIN

#: How much a run's F1 must move for ``--f1``'s last line to count it higher or lower.
CHANGED = 0.02

#: The vocabularies the persons table of docs/demo.md counts: the six there were when it was
#: measured (the seventh, written after, has its own table, "A seventh vocabulary").
FIRST_SIX = VOCABULARIES[:6]


def runs_of(folder: Path, vocabulary: str, setting: str) -> list[dict]:
    """One row's per-seed runs in ``folder``'s ``demo_<vocabulary>.json``."""
    path = folder / f"demo_{vocabulary}.json"
    rows = {r["setting"]: r["runs"] for r in json.loads(path.read_text())}
    if setting not in rows:
        raise SystemExit(f"{path} has no setting {setting!r}")
    return rows[setting]


def setting_before(key: str) -> str:
    """The row of the method before the change ``key`` names (paired_rows.BEFORE)."""
    return next(k for k in SETTINGS if BEFORE[key] in k)


def counts(
    folder: Path, setting: str, vocabularies: tuple[str, ...] = FIRST_SIX
) -> tuple[int, int, int, int, int]:
    """``(both kept, exact, runs, sixth both kept, sixth runs)`` of one row, summed."""
    both = exact = n = six = n6 = 0
    for vocabulary in vocabularies:
        runs = runs_of(folder, vocabulary, setting)
        both += sum(r["all_motions_kept"] for r in runs)
        exact += sum(r["exact"] for r in runs)
        n += len(runs)
        if vocabulary == "sixth":
            six, n6 = sum(r["all_motions_kept"] for r in runs), len(runs)
    return both, exact, n, six, n6


def f1_table(
    persons: list[str], before: str, vocabularies: tuple[str, ...], parser: argparse.ArgumentParser
) -> str:
    """Per person: mean motif-set F1 per vocabulary, ``before -> MAIN``, then exact and both.

    A last line sums the counts over the persons and says in how many runs (the
    same seed of the same person and vocabulary) the main row's F1 is higher,
    and in how many lower, than the row before's by more than :data:`CHANGED`.
    """
    lines = [
        "| person | " + " | ".join(vocabularies) + " | exact | both kept |",
        "|---" * (len(vocabularies) + 3) + "|",
    ]
    sums = np.zeros((2, 3), dtype=int)  # (before, main) x (exact, both, runs)
    higher = lower = 0
    for item in persons:
        name, _, folder = item.partition("=")
        if not folder:
            parser.error(f"give every person as NAME=DIR, got {item!r}")
        cells, counted = [], np.zeros((2, 3), dtype=int)
        for vocabulary in vocabularies:
            pair = [runs_of(Path(folder), vocabulary, s) for s in (before, MAIN)]
            f1 = [np.array([r["motif_f1"] for r in runs]) for runs in pair]
            cells.append(f"{f1[0].mean():.3f} → {f1[1].mean():.3f}")
            if [r["seed"] for r in pair[0]] != [r["seed"] for r in pair[1]]:
                raise SystemExit(f"{folder}: the two rows of {vocabulary} ran other seeds")
            higher += int(np.sum(f1[1] > f1[0] + CHANGED))
            lower += int(np.sum(f1[1] < f1[0] - CHANGED))
            for i, runs in enumerate(pair):
                counted[i] += [
                    sum(r["exact"] for r in runs),
                    sum(r["all_motions_kept"] for r in runs),
                    len(runs),
                ]
        sums += counted
        (e0, b0, n), (e1, b1, _) = counted
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {e0} → {e1} of {n} | {b0} → {b1} |")
    (e0, b0, n), (e1, b1, _) = sums
    moved = f"F1 higher by more than {CHANGED:g} in {higher} runs, lower in {lower}"
    blank = " | ".join([moved] + ["" for _ in vocabularies[1:]])
    lines.append(f"| all | {blank} | {e0} → {e1} of {n} | {b0} → {b1} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("persons", nargs="+", help="NAME=DIR")
    parser.add_argument("--before", choices=tuple(BEFORE), default="both")
    parser.add_argument("--rows", nargs="*", choices=tuple(BEFORE), default=[])
    parser.add_argument(
        "--vocabulary",
        nargs="+",
        choices=(*VOCABULARIES, "small-quick"),
        default=list(FIRST_SIX),
        help="the vocabularies counted (default: the first six)",
    )
    parser.add_argument(
        "--f1",
        action="store_true",
        help="instead: motif-set F1 per vocabulary, the row before -> the main row, and the "
        "runs exact and with both motions kept, per person",
    )
    args = parser.parse_args(argv)
    vocabularies = tuple(args.vocabulary)
    if args.f1:
        print(f1_table(args.persons, setting_before(args.before), vocabularies, parser))
        return 0
    names = [args.before, *args.rows]
    columns = [setting_before(k) for k in names] + [MAIN]
    heads = ["before"] + [f"without {k}" for k in args.rows] + ["the default"]
    print(
        "| person | both kept: "
        + " | ".join(heads)
        + " | exact: before → default | sixth both kept: before → default |"
    )
    print("|---" * (len(heads) + 3) + "|")
    total = [[0, 0, 0] for _ in columns]
    for item in args.persons:
        name, _, folder = item.partition("=")
        if not folder:
            parser.error(f"give every person as NAME=DIR, got {item!r}")
        got = [counts(Path(folder), c, vocabularies) for c in columns]
        for t, (b, e, n, _, _) in zip(total, got, strict=True):
            t[0], t[1], t[2] = t[0] + b, t[1] + e, t[2] + n
        first, last = got[0], got[-1]
        print(
            f"| {name} | {first[0]}/{first[2]} | "
            + " | ".join(str(g[0]) for g in got[1:])
            + f" | {first[1]} → {last[1]} | {first[3]} → {last[3]} of {last[4]} |"
        )
    print(
        f"| all | {total[0][0]}/{total[0][2]} | "
        + " | ".join(f"{t[0]}/{t[2]}" for t in total[1:])
        + f" | {total[0][1]} → {total[-1][1]} | |"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
