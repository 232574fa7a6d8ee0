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
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from bench_demo import SETTINGS  # sibling scripts, on sys.path
from demo_summary import VOCABULARIES
from paired_rows import BEFORE, MAIN

#: The vocabularies the persons table of docs/demo.md counts: the six there were when it was
#: measured (the seventh, written after, has its own table, "A seventh vocabulary").
FIRST_SIX = VOCABULARIES[:6]


def counts(
    folder: Path, setting: str, vocabularies: tuple[str, ...] = FIRST_SIX
) -> tuple[int, int, int, int, int]:
    """``(both kept, exact, runs, sixth both kept, sixth runs)`` of one row, summed."""
    both = exact = n = six = n6 = 0
    for vocabulary in vocabularies:
        path = folder / f"demo_{vocabulary}.json"
        rows = {r["setting"]: r["runs"] for r in json.loads(path.read_text())}
        if setting not in rows:
            raise SystemExit(f"{path} has no setting {setting!r}")
        runs = rows[setting]
        both += sum(r["all_motions_kept"] for r in runs)
        exact += sum(r["exact"] for r in runs)
        n += len(runs)
        if vocabulary == "sixth":
            six, n6 = sum(r["all_motions_kept"] for r in runs), len(runs)
    return both, exact, n, six, n6


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("persons", nargs="+", help="NAME=DIR")
    parser.add_argument("--before", choices=tuple(BEFORE), default="both")
    parser.add_argument("--rows", nargs="*", choices=tuple(BEFORE), default=[])
    parser.add_argument(
        "--vocabulary",
        nargs="+",
        choices=VOCABULARIES,
        default=list(FIRST_SIX),
        help="the vocabularies counted (default: the first six)",
    )
    args = parser.parse_args(argv)
    vocabularies = tuple(args.vocabulary)

    def setting(key: str) -> str:
        return next(k for k in SETTINGS if BEFORE[key] in k)

    names = [args.before, *args.rows]
    columns = [setting(k) for k in names] + [MAIN]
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
