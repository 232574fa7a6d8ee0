"""How every row of bench_demo.py's tables changed between two commits (or folders).

    python benchmarks/tables_change.py 8661ebd            # that commit's tables -> docs/
    python benchmarks/tables_change.py 8661ebd --new /tmp/res --vocabulary fourth sixth

When a change becomes a default, every row that starts from the main row is
run again with it. This prints, for every setting in both sets of tables (the
same name; the main row keeps its name across the change), each vocabulary's
motif-set F1 mean over the seeds, before → after, the seeds in which the
filter kept exactly the meaningful keywords and in which both motions were
kept (one number where it did not change), and the totals: cells higher,
lower and level (within 0.005), and exact and both-kept runs before and
after. ``OLD`` is a commit (``git show OLD:docs/demo_V.json``) or a folder.
"""

from __future__ import annotations

import argparse
import json
import subprocess
from pathlib import Path

import numpy as np

from demo_summary import ROWS, VOCABULARIES  # sibling script, on sys.path

SHORT = {setting: short for short, setting in ROWS.items()}
#: F1 means closer than this are level.
LEVEL = 0.005


def _tables(where: str, vocabulary: str) -> dict[str, dict] | None:
    """The rows of ``where``'s ``demo_<vocabulary>.json`` by setting; None if it has none."""
    if Path(where).is_dir():
        path = Path(where) / f"demo_{vocabulary}.json"
        if not path.exists():
            return None
        text = path.read_text()
    else:
        blob = f"{where}:docs/demo_{vocabulary}.json"
        if subprocess.run(["git", "cat-file", "-e", blob], capture_output=True).returncode:
            return None  # no such file at that commit, or no such commit
        text = subprocess.run(
            ["git", "show", blob], check=True, capture_output=True, text=True
        ).stdout
    return {r["setting"]: r for r in json.loads(text)}


def _counts(row: dict) -> tuple[float, int, int]:
    runs = row["runs"]
    return (
        float(np.mean([x["motif_f1"] for x in runs])),
        sum(bool(x["exact"]) for x in runs),
        sum(bool(x["all_motions_kept"]) for x in runs),
    )


def _arrow(a: int, b: int) -> str:
    return str(a) if a == b else f"{a} → {b}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", help="a commit, or a folder of demo_V.json files")
    parser.add_argument("--new", default="docs", help="a commit or folder (default: docs)")
    parser.add_argument(
        "--vocabulary",
        nargs="+",
        choices=VOCABULARIES,
        help="default: every vocabulary both sides have tables of",
    )
    args = parser.parse_args(argv)
    asked = args.vocabulary or list(VOCABULARIES)
    old = {v: _tables(args.old, v) for v in asked}
    new = {v: _tables(args.new, v) for v in asked}
    missing = [v for v in asked if old[v] is None or new[v] is None]
    if missing and args.vocabulary:
        parser.error(f"no tables of {missing} in {args.old} or {args.new}")
    if missing:  # e.g. a vocabulary written after the old commit
        print(f"(left out: {', '.join(missing)}, not in both {args.old} and {args.new})\n")
    args.vocabulary = [v for v in asked if v not in missing]
    if not args.vocabulary:
        parser.error(f"no vocabulary has tables in both {args.old} and {args.new}")
    names = [s for s in new[args.vocabulary[0]] if all(s in old[v] for v in args.vocabulary)]
    print("| row | " + " | ".join(args.vocabulary) + " |")
    print("|---" * (len(args.vocabulary) + 1) + "|")
    higher = lower = level = runs = 0
    exact, both = [0, 0], [0, 0]
    for name in names:
        if not name.startswith("keymotion"):
            continue  # the paper's rows do not start from the main row
        cells = []
        for v in args.vocabulary:
            (fa, ea, ba), (fb, eb, bb) = _counts(old[v][name]), _counts(new[v][name])
            cells.append(f"{fa:.2f} → {fb:.2f}; {_arrow(ea, eb)}; {_arrow(ba, bb)}")
            higher += fb - fa > LEVEL
            lower += fa - fb > LEVEL
            level += abs(fb - fa) <= LEVEL
            exact[0] += ea
            exact[1] += eb
            both[0] += ba
            both[1] += bb
            runs += len(new[v][name]["runs"])
        print(f"| {SHORT.get(name, name)} | " + " | ".join(cells) + " |")
    print()
    print(
        f"cells: {higher} higher, {lower} lower, {level} level (within {LEVEL}); of {runs} runs "
        f"the filter exact in {exact[0]} → {exact[1]}, both motions kept in {both[0]} → {both[1]}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
