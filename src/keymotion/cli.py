"""Command-line interface: parse, call the library, print. No math here.

Commands: ``learn`` (files -> model folder), ``recognize``, ``generate``,
``report``, ``formats``, and the built-in ``example`` and ``demo``. User errors
(:class:`keymotion.errors.KeymotionError`, unreadable or unwritable files) end
with one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import enum
import math
import re
import sys
import time
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from . import __version__
from .datasets import make_motif_sessions
from .errors import InvalidInputError, KeymotionError, MissingDependencyError
from .interaction import RoleReversalResult
from .io import VOCABULARY_FILES, letters_key, read_person, read_table
from .pipeline import (
    METHODS,
    RESTART_CRITERIA,
    WITHOUT_EXEMPLAR,
    KeyMotionLearner,
    method_settings,
    noise_floor_for,
)
from .sarm import INITS

if TYPE_CHECKING:
    from .tutor import SimulatedTutor

app = typer.Typer(
    name="keymotion",
    help="Learn a person's key motions from unsegmented motion (Taniguchi et al. 2008).",
    add_completion=False,
    no_args_is_help=True,
)


class Init(enum.StrEnum):
    """How EM starts (``SARM(init=...)``)."""

    random = "random"
    windows = "windows"


class Decode(enum.StrEnum):
    """How documents are read off the SARM."""

    map = "map"
    viterbi = "viterbi"


class Perform(enum.StrEnum):
    """What the robot performs for a keyword (``KeyMotionLearner(perform=...)``)."""

    rollout = "rollout"
    exemplar = "exemplar"


def _version(value: bool) -> None:
    if value:
        typer.echo(f"keymotion {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """keymotion command-line tool."""


def _note(message: str) -> None:
    """Something the user should know even with --quiet (e.g. missing samples)."""
    print(f"keymotion: note: {message}", file=sys.stderr)


# --------------------------------------------------------------------------- settings

# Every setting of ``learn``: config-file key -> (default, kind).
_LEARN_SETTINGS: dict[str, tuple[Any, str]] = {
    "files": ([], "paths"),
    "out": (None, "path"),
    "method": ("keymotion", "method"),
    "extractor": ("umemura", "extractor"),
    "criterion": ("gain", "criterion"),
    "phrases": (False, "bool"),
    "shift": (False, "bool"),
    "restart-criterion": ("likelihood", "restart-criterion"),
    "states": (10, "states"),
    "state-candidates": ([2, 3, 4, 5, 6, 8, 10, 12, 15], "ints"),
    "selection": ("heldout", "selection"),
    "iters": (5, "int"),
    "seed": (0, "int"),
    "n-init": (1, "int"),
    "order": (1, "int"),
    "constant": (100.0, "constant"),
    "self-transition": (0.964, "float"),
    "mean-duration": (None, "float"),
    "transition-prior": (0.0, "float"),
    "transition-weight": (0.0, "float"),
    "fit-transitions": (False, "bool"),
    "fit-pi": (False, "bool"),
    "reg-covar": (1e-6, "float"),
    "init": ("random", "init"),
    "init-window": (None, "int"),
    "tol": (None, "float"),
    "decode": ("map", "decode"),
    "min-duration": (1, "int"),
    "min-state": (None, "float"),
    "sort-states": (False, "bool"),
    "adapt-prior": (None, "float"),
    "anneal": (None, "float"),
    "rest-anchor": (None, "float"),
    "noise-floor": (None, "noise-floor"),
    "group-by": (None, "str"),
    "trim": (None, "trim"),
    "join-repeats": (False, "bool"),
    "join-gap": (0, "int"),
    "split-rest": (0, "split"),
    "rest": (None, "rest"),
    "group-variants": (False, "bool"),
    "joined-motions": (False, "bool"),
    "align": (False, "bool"),
    "bouts": (False, "bool"),
    "merge-shapes": (False, "bool"),
    "verify-shape": (None, "verify"),
    "split-shapes": (None, "split-shapes"),
    "perform": ("rollout", "perform"),
    "average-exemplar": (False, "bool"),
    "ub": (0.9, "float"),
    "ma": (2, "int"),
    "fmax": (0.4, "float"),
    "score-min": (-0.5, "float"),
    "max-n": (None, "int"),
    "format": (None, "str"),
    "rate": (None, "float"),
    "markers": (None, "names"),
    "channels": (None, "names"),
    "max-gap": (10, "int"),
    "min-likelihood": (0.6, "float"),
    "key": (None, "str"),
    "session": (None, "str"),
    "max-keywords": (12, "int"),
    "report": (True, "bool"),
}


def _split_names(text: str | None) -> list[str] | None:
    if text is None:
        return None
    names = [s.strip() for s in text.split(",") if s.strip()]
    if not names:
        raise InvalidInputError(f"expected comma-separated names, got {text!r}.")
    return names


def _parse_ints(text: str, what: str) -> list[int]:
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InvalidInputError(
            f"{what} {text!r} should be comma-separated integers, e.g. 3,4,5,6,8."
        ) from None
    if not values:
        raise InvalidInputError(f"{what} {text!r} holds no integers.")
    return values


def _states(text: str | None) -> int | str | None:
    """``--states``: a number of states or 'auto'."""
    if text is None or text == "auto":
        return text
    try:
        return int(text)
    except ValueError:
        raise InvalidInputError(
            f"--states {text!r} should be a whole number of states or 'auto'."
        ) from None


def _rest(text: str | None) -> float | str | None:
    """``--rest``: seconds or 'auto'."""
    if text is None or text == "auto":
        return text
    try:
        return float(text)
    except ValueError:
        raise InvalidInputError(
            f"--rest {text!r} should be a time in seconds or 'auto' (chosen from the data)."
        ) from None


def _coerce(key: str, value: Any, kind: str, where: str) -> Any:
    """Check a config-file value against the setting's kind."""

    def bad(expected: str) -> InvalidInputError:
        return InvalidInputError(f"{where}: {key} = {value!r} should be {expected}.")

    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad("an integer")
        return value
    if kind == "float":
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise bad("a number")
        return float(value)
    if kind == "bool":
        if not isinstance(value, bool):
            raise bad("true or false")
        return value
    if kind in ("str", "path"):
        if not isinstance(value, str):
            raise bad("a string")
        return value
    if kind in ("method", "extractor", "criterion", "selection", "init", "restart-criterion"):
        choices = {
            "method": _METHOD_NAMES,
            "restart-criterion": RESTART_CRITERIA,
            "extractor": ("umemura", "mdl"),
            "init": INITS,
            "criterion": ("gain", "topical"),
            "selection": ("heldout", "bic"),
        }[kind]
        if value not in choices:
            raise bad(" or ".join(repr(c) for c in choices))
        return value
    if kind == "split":
        if value == "auto":
            return value
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad("a whole number of frames, or 'auto' to choose it")
        return value
    if kind == "rest":
        if value == "auto":
            return value
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise bad("a time in seconds, or 'auto' to choose it")
        return float(value)
    if kind == "states":
        if value == "auto":
            return value
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad("an integer, or 'auto' to choose it")
        return value
    if kind == "ints":
        if isinstance(value, str):
            return _parse_ints(value, key)
        if not isinstance(value, list) or not all(
            isinstance(v, int) and not isinstance(v, bool) for v in value
        ):
            raise bad("a list of integers")
        return list(value)
    if kind == "decode":
        if value not in ("map", "viterbi"):
            raise bad("'map' or 'viterbi'")
        return value
    if kind == "perform":
        if value not in [p.value for p in Perform]:
            raise bad(" or ".join(repr(p.value) for p in Perform))
        return value
    if kind == "trim":
        return _trim(value, f"{where}: {key}")
    if kind == "verify":
        return _verify_shape(value, f"{where}: {key}")
    if kind == "split-shapes":
        return _split_shapes(value, f"{where}: {key}")
    if kind == "noise-floor":
        return _noise_floor(value, f"{where}: {key}")
    if kind == "constant":
        if value is False or (isinstance(value, str) and value.lower() == "none"):
            return None
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise bad("a number, or 'none' for no constant term")
        return float(value)
    if kind in ("names", "paths"):
        if isinstance(value, str):
            return _split_names(value) if kind == "names" else [value]
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise bad("a list of strings")
        return list(value)
    raise AssertionError(kind)  # pragma: no cover - the table above is exhaustive


def read_config(path: Path) -> dict[str, Any]:
    """Settings from a TOML (``.toml``) or YAML (``.yaml``/``.yml``) file, keys as the flags.

    Keys are the long option names without dashes in front (``states``,
    ``score-min`` or ``score_min``, ...) plus ``files``. Unknown keys and
    values of the wrong type are errors.
    """
    raw = read_table(path, "config file", (".toml", ".yaml", ".yml"))
    if not isinstance(raw, dict):
        raise InvalidInputError(f"{path}: must hold key = value settings, not a list or value.")
    out: dict[str, Any] = {}
    for k, v in raw.items():
        key = str(k).replace("_", "-")
        if key not in _LEARN_SETTINGS:
            raise InvalidInputError(
                f"{path}: unknown setting {k!r}; valid settings are "
                f"{', '.join(sorted(_LEARN_SETTINGS))}."
            )
        out[key] = _coerce(key, v, _LEARN_SETTINGS[key][1], str(path))
    if "files" in out:
        # Relative file names in a config file are relative to the file.
        out["files"] = [
            str(path.parent / f) if not Path(f).is_absolute() else f for f in out["files"]
        ]
    return out


# --method presets in the names of the settings above.
_METHOD_NAMES = tuple(METHODS)
_PRESET_KEYS = {
    "n_states": "states",
    "n_iter": "iters",
    "n_init": "n-init",
    "fit_transitions": "fit-transitions",
    "transition_weight": "transition-weight",
    "init": "init",
    "extractor": "extractor",
    "trim": "trim",
    "join_repeats": "join-repeats",
    "group_variants": "group-variants",
    "joined_motions": "joined-motions",
    "align": "align",
    "bouts": "bouts",
    "merge_shapes": "merge-shapes",
    "verify_shape": "verify-shape",
    "split_shapes": "split-shapes",
    "noise_floor": "noise-floor",
    "perform": "perform",
    "average_exemplar": "average-exemplar",
    "restart_criterion": "restart-criterion",
    "sort_states": "sort-states",
    "split_rest": "split-rest",
    "min_state": "min-state",
}


def _method_settings(method: str) -> dict[str, Any]:
    """The KeyMotionLearner arguments of a --method (a copy, safe to change)."""
    if method not in METHODS:
        raise InvalidInputError(
            f"--method {method!r} should be one of {', '.join(_METHOD_NAMES)} "
            "('paper' reproduces the paper's pipeline)."
        )
    return {k: (dict(v) if isinstance(v, dict) else v) for k, v in METHODS[method].items()}


def _chunker_settings(s: dict[str, Any]) -> dict[str, Any] | None:
    """The MDL chunker's settings among ``learn``'s (None with Umemura's extractor)."""
    if s["extractor"] != "mdl":
        return None
    chunker = {"criterion": s["criterion"], "phrases": s["phrases"]}
    if s["shift"]:
        chunker["shift"] = True  # only when asked: models saved without it read the same
    return chunker


def _preset(method: str) -> dict[str, Any]:
    """The settings of a --method, in this command's setting names."""
    preset = _method_settings(method)
    out = {name: preset[key] for key, name in _PRESET_KEYS.items()}
    out["criterion"] = (preset["chunker"] or {}).get("criterion", "gain")
    out["phrases"] = (preset["chunker"] or {}).get("phrases", False)
    out["shift"] = (preset["chunker"] or {}).get("shift", False)
    return out


def _resolve(
    flags: dict[str, Any], from_file: dict[str, Any], constant: float | None | str = "unset"
) -> dict[str, Any]:
    """Defaults, then the --method preset, then the config file, then the flags given.

    ``constant`` is the parsed ``--constant`` flag (:func:`_constant`; its None
    means no constant term, so it cannot travel in ``flags``).
    """
    settings = {k: v[0] for k, v in _LEARN_SETTINGS.items()}
    method = flags.get("method") or from_file.get("method") or settings["method"]
    settings.update(_preset(method))
    settings["method"] = method
    given = {**from_file, **{k: v for k, v in flags.items() if v is not None}}
    settings.update(given)
    if given.get("transition-prior") and "transition-weight" not in given:
        settings["transition-weight"] = 0.0  # a prior in pseudo-counts replaces the preset's
    if given.get("extractor") == "umemura" and "restart-criterion" not in given:
        settings["restart-criterion"] = "likelihood"  # Umemura's extractor has no code length
    if "trim" in given:
        settings["trim"] = _trim(given["trim"], "--trim")
        if settings["trim"] is None and "join-repeats" not in given:
            settings["join-repeats"] = False  # joining works on trimmed occurrences
    if "verify-shape" in given:
        settings["verify-shape"] = _verify_shape(given["verify-shape"], "--verify-shape")
    if "split-shapes" in given:
        settings["split-shapes"] = _split_shapes(given["split-shapes"], "--split-shapes")
    if "noise-floor" in given:
        settings["noise-floor"] = _noise_floor(given["noise-floor"], "--noise-floor")
    if not settings["join-repeats"] and "joined-motions" not in given:
        settings["joined-motions"] = False  # learned from joined occurrences
    if constant != "unset":
        settings["constant"] = constant
    return settings


def _number_or_none(value: Any) -> float | None | Any:
    """A flag text or config value as a number; None for None, False or 'none'.

    Anything else that is not a number comes back as it is, for the caller's message.
    """
    if (
        value is None
        or value is False
        or (isinstance(value, str) and value.strip().lower() == "none")
    ):
        return None
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def _fraction_or_none(value: Any, where: str, expected: str) -> float | None:
    """A flag text or config value as a number in (0, 1), or None for 'none'.

    Anything else is refused: "``where`` must be ``expected``; got ``value``".
    """
    number = _number_or_none(value)
    if number is None:
        return None
    if isinstance(number, bool) or not isinstance(number, int | float) or not 0 < number < 1:
        raise InvalidInputError(f"{where} must be {expected}; got {value!r}.")
    return float(number)


def _trim(value: Any, where: str) -> float | None:
    """``--trim`` (flag text or config value) -> a fraction in (0, 1), or None for 'none'."""
    return _fraction_or_none(
        value,
        where,
        "a fraction of the peak speed in (0, 1), e.g. 0.05, or 'none' to keep whole letter runs",
    )


def _verify_shape(value: Any, where: str) -> float | None:
    """``--verify-shape`` (flag text or config value) -> spreads > 0, or None for 'none'."""
    return _finite_number_or_none(
        value,
        where,
        "a positive number of spreads, e.g. 2, or 'none' to read occurrences from the letters "
        "alone",
        zero=False,
    )


def _finite_number_or_none(value: Any, where: str, expected: str, *, zero: bool) -> float | None:
    """A flag text or config value as a finite number > 0 (``zero``: >= 0), or None for 'none'.

    Anything else is refused: "``where`` must be ``expected``; got ``value``".
    """
    number = _number_or_none(value)
    if number is None:
        return None
    if (
        isinstance(number, bool)
        or not isinstance(number, int | float)
        or not (math.isfinite(number) and (number >= 0 if zero else number > 0))
    ):
        raise InvalidInputError(f"{where} must be {expected}; got {value!r}.")
    return float(number)


def _split_shapes(value: Any, where: str) -> float | None:
    """``--split-shapes`` (flag text or config value) -> a silhouette in (0, 1), or None."""
    return _fraction_or_none(
        value,
        where,
        "the silhouette a key motion's split in two shapes needs, in (0, 1), e.g. 0.5, or "
        "'none' for no split",
    )


def _noise_floor(value: Any, where: str) -> float | str | None:
    """``--noise-floor`` (flag text or config value) -> 'auto', a number >= 0, or None."""
    if isinstance(value, str) and value.strip().lower() == "auto":
        return "auto"
    return _finite_number_or_none(
        value,
        where,
        "'auto', a noise level >= 0 in the data's units (e.g. 0.5 for half a millimetre), or "
        "'none'",
        zero=True,
    )


def _constant(text: str | None) -> float | None | str:
    """``--constant`` text -> float, None for 'none', or the 'unset' marker."""
    if text is None:
        return "unset"
    if text.strip().lower() == "none":
        return None
    try:
        value = float(text)
    except ValueError:
        raise InvalidInputError(f"--constant must be a number or 'none', got {text!r}.") from None
    if not math.isfinite(value) or value == 0:
        raise InvalidInputError(f"--constant must be a finite non-zero number, got {text!r}.")
    return value


def _reader_options(s: dict[str, Any]) -> dict[str, Any]:
    return {
        "format": s.get("format"),
        "markers": s.get("markers"),
        "channels": s.get("channels"),
        "rate": s.get("rate"),
        "max_gap": s.get("max-gap"),
        "min_likelihood": s.get("min-likelihood"),
        "key": s.get("key"),
    }


def _read(files: Sequence[str], options: dict[str, Any], quiet: bool) -> list[Any]:
    from .readers import read_recordings

    recs = read_recordings(files, **options)
    for r in recs:
        for note in r.notes:
            _note(f"{r.source}: {note}.")
        if r.missing.any:
            _note(f"{r.source}: {r.missing.summary()}.")
    return recs


def _file_groups(
    recs: Sequence[Any], pattern: str | None, adapt_prior: float | None
) -> list[str] | None:
    """``--group-by REGEX``: every file's group, from its name (None: one group per file)."""
    if pattern is None:
        return None
    if adapt_prior is None:
        raise InvalidInputError(
            "--group-by says which files share a version of the states, which needs "
            "--adapt-prior (e.g. --adapt-prior 20); add it or drop --group-by."
        )
    try:
        regex = re.compile(pattern)
    except re.error as exc:
        raise InvalidInputError(
            f"--group-by {pattern!r} is not a regular expression: {exc}."
        ) from exc
    groups = []
    for r in recs:
        name = Path(str(r.source)).name
        found = regex.search(name)
        if found is None:
            raise InvalidInputError(
                f"--group-by {pattern!r} does not match the file name {name!r}; every file "
                "needs a group (e.g. '^(s[0-9]+)_' for s1_a.csv)."
            )
        groups.append(found.group(1) if regex.groups else found.group(0))
    counts = Counter(groups)  # in order of first appearance
    _note(
        f"--group-by: {len(counts)} groups: "
        + ", ".join(f"{g} ({n} file{'s' if n > 1 else ''})" for g, n in counts.items())
        + "."
    )
    return groups


def _apply_min_state(s: dict[str, Any], rate: float | None, given: set[str]) -> None:
    """``--min-state SECONDS`` -> Viterbi decoding with ``--min-duration`` in frames."""
    from .sarm import min_duration_for

    if rate is None:
        raise InvalidInputError(
            "--min-state needs the frame rate; the files give none, so pass --rate."
        )
    if s["decode"] == "map" and "decode" in given:
        raise InvalidInputError(
            "--min-state needs --decode viterbi (a per-frame argmax cannot enforce run "
            "lengths); drop --decode map."
        )
    if "min-duration" in given:
        raise InvalidInputError(
            f"--min-state {s['min-state']:g} and --min-duration {s['min-duration']} both set "
            "the shortest state; give one of them."
        )
    s["decode"] = "viterbi"
    s["min-duration"] = min_duration_for(float(s["min-state"]), float(rate))


def _rest_anchor_frames(seconds: float | None, rate: float | None) -> int | None:
    """``--rest-anchor SECONDS`` in frames (at least 2); None unset."""
    if seconds is None:
        return None
    if not 0 < seconds < math.inf:
        raise InvalidInputError(
            f"--rest-anchor must be a time in seconds > 0 (e.g. 1), got {seconds:g}."
        )
    if rate is None:
        raise InvalidInputError(
            "--rest-anchor needs the frame rate; the files give none, so pass --rate."
        )
    return max(2, int(round(float(seconds) * float(rate))))


def _apply_rest(s: dict[str, Any], rate: float | None, given: set[str]) -> None:
    """``--rest SECONDS`` -> ``--split-rest`` frames and ``--join-gap`` one less; or 'auto'."""
    both = [f"--{k}" for k in ("split-rest", "join-gap") if k in given]
    if both:
        raise InvalidInputError(
            f"--rest {s['rest']} sets --split-rest and --join-gap; drop {' and '.join(both)} "
            "or --rest."
        )
    if not s["join-repeats"] or s["trim"] is None:
        raise InvalidInputError(
            "--rest needs --trim and --join-repeats (stillness is measured on the trimmed "
            "occurrences); --method keymotion-positions has both."
        )
    if s["rest"] == "auto":
        s["split-rest"], s["join-gap"] = "auto", 0
        return
    if rate is None:
        raise InvalidInputError("--rest needs the frame rate; the files give none, so pass --rate.")
    if not s["rest"] > 0:
        raise InvalidInputError(f"--rest must be a time in seconds > 0, got {s['rest']!r}.")
    frames = max(2, int(round(float(s["rest"]) * float(rate))))
    s["split-rest"], s["join-gap"] = frames, frames - 1


def _positions_method(recs: Sequence[Any]) -> str | None:
    """Why ``learn`` picks ``--method keymotion-positions``, or None to keep the default.

    It does when every file is of a format with named points (C3D markers, BVH
    joints, DeepLabCut or SLEAP keypoints): positions, for which occurrences are
    trimmed to the movement (``METHODS["keymotion-positions"]``). CSV and NumPy
    files do not say what they hold, so they keep ``keymotion``.
    """
    from .readers import available_formats

    points = {spec.name for spec in available_formats() if spec.points}
    formats = sorted({r.format for r in recs})
    if not all(f in points for f in formats):
        return None
    return (
        f"{' and '.join(formats)} files hold point positions, so --method keymotion-positions "
        "is used (occurrences trimmed to the movement, repeats joined, cut at rests); pass "
        "--method keymotion to use the default for other signals."
    )


def _check_not_constant(recs: Sequence[Any]) -> None:
    X = np.concatenate([r.X for r in recs])
    flat = np.flatnonzero(X.max(axis=0) == X.min(axis=0))
    if flat.size:
        name = recs[0].channels[int(flat[0])]
        raise InvalidInputError(
            f"channel {name!r} has the same value ({X[0, flat[0]]:g}) in every frame of every "
            "file, so there is nothing to learn from it; leave it out with --channels."
        )


# --------------------------------------------------------------------------- learn

_FILES_HELP = (
    "Recording files, one session each: .csv, .npy, .npz, .c3d, .bvh, DeepLabCut .csv/.h5, "
    "SLEAP analysis .h5 (see 'keymotion formats')."
)


@app.command()
def learn(
    files: list[Path] | None = typer.Argument(None, help=_FILES_HELP, show_default=False),
    out: Path | None = typer.Option(
        None,
        "--out",
        "-o",
        help="Folder for the model and results (created).",
        show_default=False,
    ),
    config: Path | None = typer.Option(
        None,
        "--config",
        help="TOML or YAML file with these settings; flags override it.",
        show_default=False,
    ),
    method: str | None = typer.Option(
        None,
        help="Settings preset: 'keymotion' (learned transitions shrunk towards the sticky "
        "Z, 50 EM iterations, 3 restarts, MDL chunker with phrases), 'keymotion-positions' "
        "(the same for marker or keypoint positions: no prior on Z, no phrases, --trim 0.05, "
        "--join-repeats) or 'paper' (the paper's pipeline exactly, SPEC); the other options "
        "override it. (default: keymotion-positions for C3D, BVH, DeepLabCut and SLEAP "
        "files, keymotion otherwise)",
    ),
    states: str | None = typer.Option(
        None,
        help="SARM states M, or 'auto' to pick M from --state-candidates by held-out "
        "log-likelihood (or BIC, --selection bic). (default: 10)",
    ),
    state_candidates: str | None = typer.Option(
        None,
        "--state-candidates",
        help="Comma-separated numbers of states tried by --states auto. "
        "(default: 2,3,4,5,6,8,10,12,15)",
    ),
    selection: str | None = typer.Option(
        None,
        help="Criterion of --states auto: 'heldout' (5-fold, or leave-one-session-out "
        "up to 10 sessions) or 'bic'. (default: heldout)",
    ),
    iters: int | None = typer.Option(
        None, help="EM iterations. (default: 50; 5 with --method paper)"
    ),
    seed: int | None = typer.Option(None, help="Seed of the random EM start. (default: 0)"),
    n_init: int | None = typer.Option(
        None,
        "--n-init",
        help="EM restarts; --restart-criterion says which is kept. (default: 3; 1 with --method "
        "paper)",
    ),
    order: int | None = typer.Option(None, help="AR order p. (default: 1)"),
    constant: str | None = typer.Option(
        None, help="Constant term c appended to the regressor, or 'none'. (default: 100)"
    ),
    self_transition: float | None = typer.Option(
        None,
        "--self-transition",
        help="Diagonal of the sticky transition matrix Z. (default: 0.964)",
    ),
    mean_duration: float | None = typer.Option(
        None,
        "--mean-duration",
        help="Target mean time in one state, in seconds: sets --self-transition to "
        "1 - 1/(seconds x rate). Needs the rate. (default: unset)",
    ),
    transition_prior: float | None = typer.Option(
        None,
        "--transition-prior",
        help="With learned Z: pseudo-transitions per row of a Dirichlet prior centred on "
        "the sticky Z (0: maximum likelihood; large: close to the fixed Z). (default: 0)",
    ),
    transition_weight: float | None = typer.Option(
        None,
        "--transition-weight",
        help="The same prior with its strength as a share of the data: "
        "weight x transitions / states pseudo-transitions per row (1: the prior weighs as "
        "much as an average state's own transitions). Not with --transition-prior. "
        "(default: 0.5; 0 with --method paper or keymotion-positions)",
    ),
    fit_transitions: bool | None = typer.Option(
        None,
        "--fit-transitions/--fixed-transitions",
        help="Re-estimate Z by EM. (default: yes; fixed with --method paper)",
    ),
    fit_pi: bool | None = typer.Option(
        None,
        "--fit-pi/--fixed-pi",
        help="Re-estimate the initial state distribution. (default: fixed, uniform)",
    ),
    reg_covar: float | None = typer.Option(
        None, "--reg-covar", help="Added to each noise covariance's diagonal. (default: 1e-6)"
    ),
    init: Init | None = typer.Option(
        None,
        help="How EM starts: 'random' responsibilities (the paper's, SPEC 2.7) or k-means of "
        "the frames' local mean, spread and speed over windows of half, one and two times "
        "--init-window frames. "
        "(default: windows; random with --method paper)",
    ),
    init_window: int | None = typer.Option(
        None,
        "--init-window",
        help="Window of --init windows in frames. (default: the mean state duration "
        "1 / (1 - self-transition), 28 frames for 0.964)",
    ),
    tol: float | None = typer.Option(
        None, help="Stop EM when the gain per frame is below this. (default: run all --iters)"
    ),
    decode: Decode | None = typer.Option(
        None,
        help="Per-frame argmax of the posterior (paper Eq. 11) or Viterbi path. (default: map)",
    ),
    min_duration: int | None = typer.Option(
        None,
        "--min-duration",
        help="With --decode viterbi, the shortest run of a state in frames. (default: 1)",
    ),
    min_state: float | None = typer.Option(
        None,
        "--min-state",
        help="Shortest time in one state, in seconds: decodes with Viterbi and sets "
        "--min-duration to round(seconds x rate); 0 decodes per frame. Needs the rate. It "
        "removes the chatter that spells one repetition many ways (it helps IMU data such as "
        "physio-pted); on quick gestures recorded as positions it hurts "
        "(docs/min_state.md). --decode or --min-duration replace the preset's. "
        "(default: 0.5 with --method keymotion; 0 with paper and keymotion-positions)",
    ),
    sort_states: bool | None = typer.Option(
        None,
        "--sort-states/--no-sort-states",
        help="Number the states by how many frames they explain, so letter 0 is the most "
        "used state (usually the rest). (default: yes; no with --method paper)",
    ),
    adapt_prior: float | None = typer.Option(
        None,
        "--adapt-prior",
        help="Give every state its own version in every input file (e.g. one person each), "
        "tied to the shared state by a prior worth this many frames; the files' documents "
        "are read with their own version, new recordings with the shared states. It helps "
        "where people move differently (mocap6), not keyword discovery (physio-pted); "
        "figures in docs/demo.md, 'Each recording's own version'. (default: unset, one version)",
    ),
    anneal: float | None = typer.Option(
        None,
        "--anneal",
        metavar="BETA",
        help="EM with deterministic annealing: every E-step raises the emission likelihoods "
        "to a power that rises from BETA (in (0, 1], e.g. 0.1) to 1 over the first half of "
        "--iters. With --adapt-prior per person it segments mocap6 better; it hurts keyword "
        "discovery on the simulated person (docs/demo.md, 'Annealing'). (default: unset, "
        "plain EM)",
    ),
    rest_anchor: float | None = typer.Option(
        None,
        "--rest-anchor",
        metavar="SECONDS",
        help="Fit and read the states on the positions relative to where the hand rests, "
        "anchored at every still run of at least SECONDS (longer than the pauses inside a "
        "motion, e.g. 1). For small quick gestures, which absolute positions read as jitter "
        "between a rest state per place; it costs larger motions with sensor noise "
        "(docs/demo.md, 'Small quick motions'). Needs --perform exemplar (keymotion-positions). "
        "(default: unset, absolute positions)",
    ),
    noise_floor: str | None = typer.Option(
        None,
        "--noise-floor",
        help="Every state's noise gets the variance of a white noise of this standard "
        "deviation per channel (the data's units) on top of its own, so no state predicts a "
        "frame better; the AR matrices are fitted as before. 'auto' (needs --trim) takes the "
        "noise as large as what the trim calls still: --trim times the peak speed, over "
        "sqrt(channels). With a clean sensor the states of a resting hand otherwise differ by "
        "a fraction of a millimetre and one motion is spelled anew in every repetition "
        "(docs/demo.md, 'A noise floor under the states'). (default: none)",
    ),
    group_by: str | None = typer.Option(
        None,
        "--group-by",
        metavar="REGEX",
        help="With --adapt-prior: which files share a version, e.g. one person's. A "
        "regular expression searched in every file name; its first group (or the whole "
        "match) names the file's group, so '^(s[0-9]+)_' groups s1_a.csv with s1_b.csv. "
        "(default: every file its own group)",
    ),
    trim: str | None = typer.Option(
        None,
        "--trim",
        help="Trim keyword occurrences to the movement: drop leading and trailing frames "
        "slower than this fraction of the occurrence's peak speed, e.g. 0.05 for positions "
        "(markers, keypoints); 'none' keeps whole letter runs (and, unless given, turns "
        "--join-repeats off). Leave unset for IMU or joint-angle data. (default: unset; "
        "0.05 with --method keymotion-positions)",
    ),
    join_repeats: bool | None = typer.Option(
        None,
        "--join-repeats/--no-join-repeats",
        help="With --trim: occurrences of a keyword with no rest between them are one "
        "occurrence (a key motion done several times in one movement). (default: no; yes "
        "with --method keymotion-positions)",
    ),
    join_gap: int | None = typer.Option(
        None,
        "--join-gap",
        help="With --join-repeats: also join occurrences of a keyword at most this many "
        "frames apart (a brief pause at a turning point); with --method "
        "keymotion-positions it replaces the chosen rest. (default: 0, only touching ones; "
        "chosen from the data with --method keymotion-positions)",
    ),
    rest: str | None = typer.Option(
        None,
        "--rest",
        help="The shortest rest between two movements, in seconds: sets --split-rest to "
        "round(seconds x rate) and --join-gap to one frame less, so shorter stills are pauses "
        "inside a movement and longer ones rests. Needs the rate. Choose it above your "
        "subjects' pauses; 'auto' chooses it from the data, the rest at which each keyword's "
        "occurrences are most alike in length (docs/demo.md, 'Cut at rests'). "
        "(default: unset)",
    ),
    split_rest: int | None = typer.Option(
        None,
        "--split-rest",
        help="With --trim: cut an occurrence where the hand is still inside it for at least "
        "this many frames (a rest between two movements); with --join-gap one less, shorter "
        "stills are pauses and longer ones rests. (default: 0, never cut; chosen from the "
        "data with --method keymotion-positions, as --rest auto)",
    ),
    group_variants: bool | None = typer.Option(
        None,
        "--group-variants/--no-group-variants",
        help="Keywords of three or more letters one letter apart (inserted, dropped or "
        "changed), or one of four or more letters inside a longer one, are spellings of one "
        "key motion: one keyword, the most frequent spelling, with the occurrences of all. "
        "(default: no; yes with --method keymotion-positions)",
    ),
    joined_motions: bool | None = typer.Option(
        None,
        "--joined-motions/--no-joined-motions",
        help="With --join-repeats: when most of a keyword's occurrences are joined from two "
        "or more (a motion the letters spell as two halves), its motion is learned from the "
        "most frequent joined reading, what the person performs in one go. (default: no; yes "
        "with --method keymotion-positions)",
    ),
    align: bool | None = typer.Option(
        None,
        "--align/--no-align",
        help="Re-align every key motion's occurrences to its own trajectory: the medoid "
        "occurrence is matched along the recordings by subsequence DTW, and a match that "
        "overlaps an occurrence by half or more and is at least as long replaces it (a "
        "circle found as its half grows to the whole circle). Only the occurrences move. "
        "(default: no; with --method keymotion-positions too since 2026-12-25: whole "
        "movements, --bouts, give occurrences their extent, and through sensor noise "
        "alignment costs F1)",
    ),
    bouts: bool | None = typer.Option(
        None,
        "--bouts/--no-bouts",
        help="Extend every occurrence to the whole movement it is part of, from the rest "
        "before it to the rest after it (needs --trim and --split-rest or --rest): a keyword "
        "read over one loop of a figure-eight has the whole figure-eight as its occurrence, "
        "and keywords whose movements are the same become one key motion (docs/demo.md). "
        "(default: no; yes with --method keymotion-positions)",
    ),
    merge_shapes: bool | None = typer.Option(
        None,
        "--merge-shapes/--no-merge-shapes",
        help="With --bouts: make key motions whose exemplars' trajectories are within their "
        "spread of each other one key motion (two whole readings of one motion met in "
        "different repetitions; docs/demo.md, 'Key motions of one shape'). (default: no; yes "
        "with --method keymotion-positions)",
    ),
    average_exemplar: bool | None = typer.Option(
        None,
        "--average-exemplar/--no-average-exemplar",
        help="With --perform exemplar: perform the DTW barycentre of a key motion's "
        "occurrences (its medoid's timing and size, the sensor's noise averaged out) instead "
        "of the one recorded medoid; the shape checks compare with it too (docs/demo.md, 'The "
        "exemplar averaged'). (default: no; yes with --method keymotion-positions)",
    ),
    verify_shape: str | None = typer.Option(
        None,
        "--verify-shape",
        help="With --perform exemplar: a key motion's occurrence counts, in training and in "
        "a new recording (the person's reactions, keymotion recognize), only where its DTW "
        "distance to the key motion's exemplar is at most this many times the key motion's "
        "spread (the median distance of its training occurrences); 'none' reads them from "
        "the letters alone "
        "(docs/demo.md, 'Recognised where it looks like the key motion'). (default: none; 2 "
        "with --method keymotion-positions)",
    ),
    split_shapes: str | None = typer.Option(
        None,
        "--split-shapes",
        help="With --perform exemplar: a key motion whose occurrences split in two shapes "
        "(2-medoids on their DTW distances) with at least this mean silhouette becomes two, "
        "or gives the movements of another key motion to it; 'none' splits nothing "
        "(docs/demo.md, 'Key motions of two shapes, split'). (default: none; 0.5 with --method "
        "keymotion-positions)",
    ),
    perform: Perform | None = typer.Option(
        None,
        help="What the robot performs for a keyword: 'rollout', the AR rollout of its letters "
        "with their mean durations (the paper), or 'exemplar', its most typical recorded "
        "occurrence (the medoid of their shapes under DTW). (default: rollout; exemplar with "
        "--method keymotion-positions)",
    ),
    extractor: str | None = typer.Option(
        None,
        help="Keyword extractor: 'mdl' (minimum description length, no thresholds) or "
        "'umemura' (the paper's; --ub --ma --fmax --score-min --max-n apply). "
        "(default: mdl; umemura with --method paper)",
    ),
    criterion: str | None = typer.Option(
        None,
        help="MDL keywords: 'gain' (words worth the most bits) or 'topical' (words that "
        "concentrate in some recordings). (default: gain)",
    ),
    phrases: bool | None = typer.Option(
        None,
        "--phrases/--no-phrases",
        help="MDL: a second search over the words, so a motion made of several words "
        "(strokes it shares with other motions) is one keyword. (default: yes with "
        "--method keymotion; no with keymotion-positions)",
    ),
    shift: bool | None = typer.Option(
        None,
        "--shift/--no-shift",
        help="MDL: also move each word along the cycle it repeats in, so a motion repeated "
        "with rests between is read from its start, not across a rest (docs/demo.md, "
        "'Words along their cycles'). (default: no)",
    ),
    restart_criterion: str | None = typer.Option(
        None,
        "--restart-criterion",
        help="Which EM restart to keep: 'description_length' (the one whose documents the "
        "MDL chunker codes in the fewest bits; --extractor mdl) or 'likelihood' (the "
        "highest log-likelihood). (default: description_length; likelihood with --method "
        "paper)",
    ),
    ub: float | None = typer.Option(None, help="Extractor UB. (default: 0.9)"),
    ma: int | None = typer.Option(None, help="Extractor MA (listed iff DF2 > MA). (default: 2)"),
    fmax: float | None = typer.Option(None, help="Extractor F_max. (default: 0.4)"),
    score_min: float | None = typer.Option(
        None, "--score-min", help="Extractor score_min. (default: -0.5)"
    ),
    max_n: int | None = typer.Option(
        None, "--max-n", help="Longest n-gram in the word list. (default: no limit)"
    ),
    format: str | None = typer.Option(
        None, "--format", help="Input format for every file. (default: from the file name)"
    ),
    rate: float | None = typer.Option(
        None, help="Frames per second (overrides the files'). (default: from the files)"
    ),
    markers: str | None = typer.Option(
        None,
        help="Comma-separated C3D markers, BVH joints, DeepLabCut body parts or SLEAP "
        "nodes to use. (default: all)",
    ),
    channels: str | None = typer.Option(
        None, help="Comma-separated channel names to use, in this order. (default: all)"
    ),
    max_gap: int | None = typer.Option(
        None, "--max-gap", help="Longest run of missing frames to interpolate. (default: 10)"
    ),
    min_likelihood: float | None = typer.Option(
        None,
        "--min-likelihood",
        help="DeepLabCut likelihood below which a point is missing. (default: 0.6)",
    ),
    key: str | None = typer.Option(None, help="Array to read from .npz files."),
    session: str | None = typer.Option(
        None, help="Session drawn in the report. (default: the one with most keywords)"
    ),
    max_keywords: int | None = typer.Option(
        None, "--max-keywords", help="Keywords drawn in the report. (default: 12)"
    ),
    report: bool | None = typer.Option(
        None, "--report/--no-report", help="Write report.html (needs matplotlib). (default: yes)"
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bars or tables."),
) -> None:
    """Learn key motions from recording files and write a model folder.

    Fits a SARM to all FILES (one session each), writes each as a document,
    extracts keywords and their motions, and writes into --out: model.json +
    model.npz (the model), keywords.json, documents.json, frames.csv (the
    state of every frame, -1 where none) and report.html.
    """
    flags = {
        "files": [str(f) for f in files] if files else None,
        "out": None if out is None else str(out),
        "method": method,
        "extractor": extractor,
        "restart-criterion": restart_criterion,
        "criterion": criterion,
        "phrases": phrases,
        "shift": shift,
        "states": _states(states),
        "state-candidates": None
        if state_candidates is None
        else _parse_ints(state_candidates, "--state-candidates"),
        "selection": selection,
        "iters": iters,
        "seed": seed,
        "n-init": n_init,
        "order": order,
        "self-transition": self_transition,
        "mean-duration": mean_duration,
        "transition-prior": transition_prior,
        "transition-weight": transition_weight,
        "fit-transitions": fit_transitions,
        "fit-pi": fit_pi,
        "reg-covar": reg_covar,
        "init": None if init is None else init.value,
        "init-window": init_window,
        "tol": tol,
        "decode": None if decode is None else decode.value,
        "min-duration": min_duration,
        "min-state": min_state,
        "sort-states": sort_states,
        "adapt-prior": adapt_prior,
        "anneal": anneal,
        "rest-anchor": rest_anchor,
        "noise-floor": noise_floor,
        "group-by": group_by,
        "trim": trim,
        "join-repeats": join_repeats,
        "join-gap": join_gap,
        "split-rest": split_rest,
        "rest": _rest(rest),
        "group-variants": group_variants,
        "joined-motions": joined_motions,
        "align": align,
        "bouts": bouts,
        "merge-shapes": merge_shapes,
        "verify-shape": verify_shape,
        "split-shapes": split_shapes,
        "perform": None if perform is None else perform.value,
        "average-exemplar": average_exemplar,
        "ub": ub,
        "ma": ma,
        "fmax": fmax,
        "score-min": score_min,
        "max-n": max_n,
        "format": format,
        "rate": rate,
        "markers": _split_names(markers),
        "channels": _split_names(channels),
        "max-gap": max_gap,
        "min-likelihood": min_likelihood,
        "key": key,
        "session": session,
        "max-keywords": max_keywords,
        "report": report,
    }
    c = _constant(constant)
    from_file = read_config(config) if config is not None else {}
    s = _resolve(flags, from_file, c)
    if not s["files"]:
        raise InvalidInputError("no recording files given; pass them as arguments or in --config.")
    if not s["out"]:
        raise InvalidInputError('no output folder; pass --out DIR (or out = "DIR" in --config).')
    out_dir = Path(s["out"])
    if out_dir.exists() and not out_dir.is_dir():
        raise InvalidInputError(f"--out {out_dir} exists and is not a folder.")
    console = Console(quiet=quiet)
    reader = _reader_options(s)
    recs = _read(s["files"], reader, quiet)
    _check_not_constant(recs)
    if flags["method"] is None and "method" not in from_file:
        positions = _positions_method(recs)
        if positions is not None:
            _note(positions)
            s = _resolve({**flags, "method": "keymotion-positions"}, from_file, c)
    for key in ("extractor", "criterion", "selection", "restart-criterion"):
        _coerce(key, s[key], _LEARN_SETTINGS[key][1], f"--{key}")
    if s["mean-duration"] is not None:
        from .sarm import self_transition_for

        if recs[0].rate is None:
            raise InvalidInputError(
                "--mean-duration needs the frame rate; the files give none, so pass --rate."
            )
        s["self-transition"] = self_transition_for(s["mean-duration"], recs[0].rate)
    given = {k for k, v in flags.items() if v is not None} | set(from_file)
    if "join-gap" in given and s["split-rest"] == "auto" and not {"split-rest", "rest"} & given:
        s["split-rest"] = 0  # a gap given by hand replaces the preset's chosen rest
    if s["min-state"] is not None and not 0 <= s["min-state"] < math.inf:
        raise InvalidInputError(
            f"--min-state must be a finite number of seconds >= 0 (0 decodes per frame), got "
            f"{s['min-state']:g}."
        )
    if "min-state" not in given and s["min-state"]:
        if {"decode", "min-duration"} & given:
            s["min-state"] = None  # decoding given in frames replaces the preset's seconds
        elif recs[0].rate is None:
            _note(
                f"the files give no frame rate, so --method {s['method']}'s shortest state "
                f"({s['min-state']:g} s) is not applied and states are decoded per frame; "
                "pass --rate to apply it (or --min-state 0 to say so)."
            )
            s["min-state"] = None
    if s["min-state"]:
        _apply_min_state(s, recs[0].rate, given)
    if s["rest"] is not None:
        _apply_rest(s, recs[0].rate, given)
    s["rest-anchor-frames"] = _rest_anchor_frames(s["rest-anchor"], recs[0].rate)
    if s["noise-floor"] == "auto" and s["trim"] is None:
        if "noise-floor" not in given:
            s["noise-floor"] = None  # the preset's floor is measured with the trim
        else:
            raise InvalidInputError(
                "--noise-floor auto measures the noise from what --trim calls still, and --trim "
                "is off; give --trim (e.g. 0.05), or --noise-floor none or a number in the "
                "data's units."
            )
    if "bouts" not in given and (s["trim"] is None or s["split-rest"] == 0):
        s["bouts"] = False  # a bout runs from rest to rest; without a rest the preset's is off
    if not s["bouts"] and "merge-shapes" not in given:
        s["merge-shapes"] = False  # it compares whole movements, the bouts
    if s["perform"] != "exemplar":
        for key, value in WITHOUT_EXEMPLAR.items():  # they work on the exemplar
            if _PRESET_KEYS[key] not in given:
                s[_PRESET_KEYS[key]] = value
    if s["states"] == "auto":
        s["states"] = _select_states(s, [r.X for r in recs], out_dir, console)
    learner = KeyMotionLearner(
        n_states=s["states"],
        **_sarm_settings(s),
        ub=s["ub"],
        ma=s["ma"],
        fmax=s["fmax"],
        score_min=s["score-min"],
        max_n=s["max-n"],
        decode=s["decode"],
        min_duration=s["min-duration"],
        sort_states=s["sort-states"],
        adapt_prior=s["adapt-prior"],
        trim=s["trim"],
        join_repeats=s["join-repeats"],
        join_gap=s["join-gap"],
        split_rest=s["split-rest"],
        group_variants=s["group-variants"],
        joined_motions=s["joined-motions"],
        align=s["align"],
        bouts=s["bouts"],
        merge_shapes=s["merge-shapes"],
        verify_shape=s["verify-shape"],
        split_shapes=s["split-shapes"],
        noise_floor=s["noise-floor"],
        perform=s["perform"],
        average_exemplar=s["average-exemplar"],
        extractor=s["extractor"],
        restart_criterion=s["restart-criterion"],
        chunker=_chunker_settings(s),
        random_state=s["seed"],
        progress=not quiet,
    )
    groups = _file_groups(recs, s["group-by"], s["adapt-prior"])
    t0 = time.perf_counter()
    learner.fit([r.X for r in recs], groups=groups)
    elapsed = time.perf_counter() - t0
    first = recs[0]
    rate_used = first.rate
    paths = _write_results(
        out_dir,
        learner,
        names=[r.name for r in recs],
        data=[r.X for r in recs],
        channels=first.channels,
        rate=rate_used,
        units=first.units,
        sessions=[_session_info(r) for r in recs],
        reader={k: v for k, v in reader.items() if k != "format"},
    )
    n_frames = sum(r.n_frames for r in recs)
    annealed = "" if learner.anneal is None else f" (annealed from {learner.anneal:g})"
    shortest = ""
    if learner.decode == "viterbi" and learner.min_duration > 1:
        secs = f", {learner.min_duration / rate_used:.2f} s" if rate_used else ""
        shortest = f" (each at least {learner.min_duration} frames{secs})"
    console.print(
        f"[bold]keymotion learn[/]: {len(recs)} sessions, {n_frames} frames "
        f"({len(first.channels)} channels{f' at {rate_used:g} Hz' if rate_used else ''}); "
        f"{learner.n_states} states{shortest}, {learner.model_.n_iter_} EM iterations"
        f"{annealed} in {elapsed:.1f} s, "
        f"log-likelihood {learner.model_.loglik_history_[-1]:.6g}; "
        f"{len(learner.keywords_)} keywords"
    )
    _noise_floor_line(console, learner)
    _rest_anchor_line(console, learner, rate_used)
    _rest_line(console, learner, rate_used)
    _keyword_table(console, learner, rate_used)
    if s["report"]:
        _report(out_dir, s["session"], s["max-keywords"], console, quiet, paths)
    console.print(f"Wrote {', '.join(p.name for p in paths)} to {out_dir}.")


def _sarm_settings(s: dict[str, Any]) -> dict[str, Any]:
    """The SARM arguments among ``learn``'s resolved settings (shared by --states auto)."""
    return {
        "n_iter": s["iters"],
        "order": s["order"],
        "constant": s["constant"],
        "self_transition": s["self-transition"],
        "fit_transitions": s["fit-transitions"],
        "transition_prior": s["transition-prior"],
        "transition_weight": s["transition-weight"],
        "fit_pi": s["fit-pi"],
        "reg_covar": s["reg-covar"],
        "init": s["init"],
        "init_window": s["init-window"],
        "n_init": s["n-init"],
        "tol": s["tol"],
        "anneal": s["anneal"],
        "rest_anchor": s["rest-anchor-frames"],
    }


def _select_states(s: dict[str, Any], sessions: list[Any], out_dir: Path, console: Console) -> int:
    """``--states auto``: fit every candidate, print the curve, write selection.json."""
    from .io import write_json
    from .selection import select_n_states

    candidates = s["state-candidates"]
    if any(m < 1 for m in candidates):
        raise InvalidInputError(f"--state-candidates {candidates} must all be >= 1.")
    floor = noise_floor_for(s["noise-floor"], sessions, s["trim"])  # as the learner's
    with console.status(
        f"Choosing the number of states among {candidates} ({s['selection']})", spinner="dots"
    ):
        sel = select_n_states(
            sessions,
            candidates,
            criterion=s["selection"],
            random_state=s["seed"],
            noise_floor=floor,
            **_sarm_settings(s),
        )
    console.print(sel.table())
    console.print(f"--states auto: M = {sel.best} ({sel.criterion}).")
    if sel.at_largest:
        larger = ",".join(str(sel.best + k * max(1, sel.best // 3)) for k in range(3))
        _note(
            f"M = {sel.best} is the largest of --state-candidates, so the {sel.criterion} "
            f"curve may improve further; try larger ones (e.g. --state-candidates {larger})."
        )
    out_dir.mkdir(parents=True, exist_ok=True)
    write_json(
        out_dir / "selection.json",
        {
            "format": "keymotion.selection",
            "version": 1,
            "criterion": sel.criterion,
            "best": int(sel.best),
            "candidates": [int(m) for m in sel.candidates],
            "bic": [float(v) for v in sel.bic],
            "heldout": None if sel.heldout is None else [float(v) for v in sel.heldout],
        },
    )
    return int(sel.best)


def _session_info(rec: Any) -> Any:
    from .io import SessionInfo

    return SessionInfo(
        name=rec.name,
        n_frames=rec.n_frames,
        first_row=rec.first_row,
        n_rows=rec.n_rows,
        missing=rec.missing.as_dict(),
    )


def _write_results(
    out_dir: Path,
    learner: KeyMotionLearner,
    *,
    names: list[str],
    data: list[Any],
    channels: Sequence[str],
    rate: float | None,
    units: str | None,
    sessions: list[Any],
    reader: dict[str, Any],
    kept: Sequence[tuple[int, ...]] | None = None,
) -> list[Path]:
    from .io import documents_record, keywords_record, save_learner, write_frames_csv, write_json

    offsets = [s.first_row for s in sessions]
    save_learner(
        learner,
        out_dir,
        channels=channels,
        rate=rate,
        units=units,
        sessions=sessions,
        data=data,
        reader=reader,
    )
    paths = [out_dir / "model.json", out_dir / "model.npz", out_dir / "training.npz"]
    paths.append(
        write_json(out_dir / "keywords.json", keywords_record(learner, names, kept, offsets))
    )
    paths.append(write_json(out_dir / "documents.json", documents_record(learner, names, offsets)))
    paths.append(
        write_frames_csv(
            out_dir / "frames.csv",
            learner.documents_,
            names,
            [s.n_rows for s in sessions],
            offsets,
        )
    )
    return paths


def _report(
    out_dir: Path,
    session: str | None,
    max_keywords: int,
    console: Console,
    quiet: bool,
    paths: list[Path],
) -> None:
    from .report import write_report

    try:
        with console.status("Drawing the report", spinner="dots"):
            paths.append(write_report(out_dir, session=session, max_keywords=max_keywords))
    except MissingDependencyError as exc:
        _note(f"report.html not written: {exc}")


def _rest_line(console: Console, learner: KeyMotionLearner, rate: float | None) -> None:
    """With ``split_rest="auto"``: which rest was chosen, and from how many candidates."""
    if learner.rest_curve_ is None:
        return
    n = learner.split_rest_
    secs = f" ({n / rate:.2f} s)" if rate else ""
    console.print(
        f"rest chosen from the data: {n} frames{secs}, the most alike occurrence lengths of "
        f"{len(learner.rest_curve_)} candidates; occurrences cut at stills that long, joined "
        "across shorter ones."
    )
    if learner.bout_rest_curve_ is not None:
        m = learner.bout_rest_
        secs = f" ({m / rate:.2f} s)" if rate else ""
        console.print(
            f"movements end at rests of {m} frames{secs} or more, the most alike whole "
            f"movements of {len(learner.bout_rest_curve_)} candidates."
        )


def _noise_floor_line(console: Console, learner: KeyMotionLearner) -> None:
    """With a noise floor: how large it was, and where ``auto`` took it from."""
    floor = getattr(learner, "noise_floor_", None)
    if floor is None:
        return
    how = (
        "measured from what the trim calls still (--noise-floor auto)"
        if learner.noise_floor == "auto"
        else "as given (--noise-floor)"
    )
    console.print(
        f"noise floor under the states: {floor:.3g} per channel, in the data's units; {how}."
    )


def _rest_anchor_line(console: Console, learner: KeyMotionLearner, rate: float | None) -> None:
    """With ``rest_anchor``: the states read positions relative to the rest posture."""
    if learner.rest_anchor is None:
        return
    seconds = f" ({learner.rest_anchor / rate:.2f} s)" if rate else ""
    console.print(
        "states fitted and read on the positions relative to the rest posture, anchored at "
        f"rests of {learner.rest_anchor} frames{seconds} or more (--rest-anchor)."
    )


def _keyword_table(console: Console, learner: KeyMotionLearner, rate: float | None) -> None:
    if not learner.keywords_:
        console.print(
            "No keyword found; try more sessions, fewer --states, more --iters or a lower --ma."
        )
        return
    table = Table(title="Keywords")
    spellings = any(len(learner.spellings(kw)) > 1 for kw in learner.keywords_)
    columns = ("keyword", *(("spellings",) if spellings else ()), "DF1", "DF2", "score")
    for col in (*columns, "occurrences", "motion"):
        table.add_column(col, justify="left" if col in ("keyword", "spellings") else "right")
    for kw in learner.keywords_:
        parent = learner.read_as(kw)  # a key motion split off another: the other's entry
        entry = learner.extraction_.wordlist[parent]
        n = len(learner.motions_[kw].trajectory)
        others = " ".join(letters_key(v) for v in learner.spellings(kw) if v != kw)
        table.add_row(
            str(list(kw)) + (f" split from {list(parent)}" if parent != kw else ""),
            *((others,) if spellings else ()),
            str(entry.df1),
            str(entry.df2),
            f"{entry.score:.3f}",
            str(len(learner.occurrences_[kw])),
            f"{n / rate:.2f} s" if rate else f"{n} frames",
        )
    console.print(table)


# --------------------------------------------------------------------------- recognize


@app.command()
def recognize(
    model_dir: Path = typer.Argument(..., help="Model folder from 'keymotion learn'."),
    files: list[Path] = typer.Argument(..., help="New recordings to search for keywords."),
    json_out: Path | None = typer.Option(
        None, "--json", help="Also write the occurrences to this JSON file.", show_default=False
    ),
    format: str | None = typer.Option(None, "--format", help="Input format. (default: guess)"),
    rate: float | None = typer.Option(None, help="Frames per second of the files."),
    markers: str | None = typer.Option(
        None, help="Markers/joints/body parts/nodes to use. (default: as in training)"
    ),
    channels: str | None = typer.Option(
        None, help="Channel names to use. (default: the model's channels)"
    ),
    max_gap: int | None = typer.Option(
        None,
        "--max-gap",
        help="Longest run of missing frames to interpolate. (default: as in training)",
    ),
    min_likelihood: float | None = typer.Option(
        None, "--min-likelihood", help="DeepLabCut likelihood cut. (default: as in training)"
    ),
    key: str | None = typer.Option(None, help="Array to read from .npz files."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No table."),
) -> None:
    """Find the learned keywords in new recordings with a saved model.

    Each file is decoded with the frozen SARM, written as a document and cut
    with the training word list; the pieces that are keywords are reported
    as 0-based frame rows of the file (stop exclusive).
    """
    from .io import load_model, recognition_record, write_json

    saved = load_model(model_dir)
    options = dict(saved.reader)
    given = {
        "format": format,
        "rate": rate,
        "markers": _split_names(markers),
        "channels": _split_names(channels),
        "max_gap": max_gap,
        "min_likelihood": min_likelihood,
        "key": key,
    }
    options.update({k: v for k, v in given.items() if v is not None})
    if options.get("channels") is None:
        options["channels"] = list(saved.channels)
    from .readers import read_recording

    console = Console(quiet=quiet)
    found: dict[str, list[Any]] = {}
    offsets: dict[str, int] = {}
    for f in files:
        rec = read_recording(f, **options)
        for note in rec.notes:
            _note(f"{rec.source}: {note}.")
        if rec.missing.any:
            _note(f"{rec.source}: {rec.missing.summary()}.")
        _check_rate(rec, saved.rate)
        if rec.channels != saved.channels:
            raise InvalidInputError(
                f"{rec.source} gives channels {list(rec.channels)}; the model was trained on "
                f"{list(saved.channels)}."
            )
        found[rec.name] = saved.learner.recognize(rec.X)
        offsets[rec.name] = rec.first_row
    record = recognition_record(found, offsets, saved.rate)
    table = Table(title="Keywords found")
    for col in ("file", "keyword", "start", "stop", "seconds"):
        left = col in ("file", "keyword")
        table.add_column(col, justify="left" if left else "right", overflow="fold")
    names = _file_labels([e["session"] for e in record["sessions"]])
    total = 0
    for entry, name in zip(record["sessions"], names, strict=True):
        for o in entry["occurrences"]:
            total += 1
            secs = f"{o['start_s']:.2f}-{o['stop_s']:.2f}" if "start_s" in o else "-"
            table.add_row(
                name,
                str(o["keyword"]),
                str(o["start"]),
                str(o["stop"]),
                secs,
            )
    if total:
        console.print(table)
    console.print(f"{total} keyword occurrence(s) in {len(files)} file(s).")
    if json_out is not None:
        write_json(json_out, record)
        console.print(f"Wrote {json_out}.")


def _file_labels(paths: Sequence[str]) -> list[str]:
    """Table labels of files: their names where those tell them apart, else the paths.

    >>> _file_labels(["a/s1.csv", "a/s2.csv"])
    ['s1.csv', 's2.csv']
    >>> _file_labels(["a/s1.csv", "b/s1.csv"])
    ['a/s1.csv', 'b/s1.csv']
    """
    names = [Path(p).name for p in paths]
    return names if len(set(names)) == len(names) else list(paths)


def _check_rate(rec: Any, model_rate: float | None) -> None:
    if (
        rec.rate is not None
        and model_rate is not None
        and abs(rec.rate - model_rate) > (1e-6 * model_rate)
    ):
        raise InvalidInputError(
            f"{rec.source} is sampled at {rec.rate:g} Hz but the model learned at "
            f"{model_rate:g} Hz; resample the file (or give --rate if its rate is wrong)."
        )


# --------------------------------------------------------------------------- generate


@app.command()
def generate(
    model_dir: Path = typer.Argument(..., help="Model folder from 'keymotion learn'."),
    keyword: str = typer.Option(
        ..., "--keyword", "-k", help="The keyword's states, e.g. 7,9,4,3.", show_default=False
    ),
    out: Path = typer.Option(
        ...,
        "--out",
        "-o",
        help="Output file: .csv (frame, t, channels) or .npy.",
        show_default=False,
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing on success."),
) -> None:
    """Write a keyword's motion as a trajectory in the training channels.

    The motion runs the keyword's states one after the other for their learned
    durations from the learned start point (a noise-free AR rollout). The CSV
    has a header frame, t (seconds, if the rate is known) and the channel
    names, and reads back as a recording.
    """
    from .io import load_model, parse_letters, write_trajectory_csv

    suffix = out.suffix.lower()
    if suffix not in (".csv", ".npy"):
        raise InvalidInputError(f"--out must end in .csv or .npy, got {out.name!r}.")
    kw = parse_letters(keyword)
    saved = load_model(model_dir)
    learner = saved.learner
    if kw not in learner.motions_:
        known = ", ".join(letters_key(k) for k in learner.keywords_) or "none"
        raise InvalidInputError(
            f"{list(kw)} is not a keyword of this model; its keywords are: {known}."
        )
    traj = learner.motion(kw).trajectory
    if suffix == ".npy":
        out.parent.mkdir(parents=True, exist_ok=True)
        np.save(out, traj, allow_pickle=False)
    else:
        write_trajectory_csv(out, traj, saved.channels, saved.rate)
    if not quiet:
        length = f"{len(traj) / saved.rate:.2f} s" if saved.rate else f"{len(traj)} frames"
        typer.echo(
            f"Wrote {out}: keyword {list(kw)}, {len(traj)} frames ({length}), channels "
            f"{', '.join(saved.channels)}."
        )


# --------------------------------------------------------------------------- report


@app.command()
def report(
    model_dir: Path = typer.Argument(..., help="Model folder from 'keymotion learn'."),
    out: Path | None = typer.Option(
        None,
        "--out",
        "-o",
        help="Output file. (default: MODEL_DIR/report.html)",
        show_default=False,
    ),
    session: str | None = typer.Option(
        None, help="Session to draw (file name or 0-based index). (default: most keywords)"
    ),
    max_keywords: int = typer.Option(12, "--max-keywords", help="Keywords drawn as figures."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing on success."),
) -> None:
    """Draw (again) the HTML report of a model folder: one self-contained file.

    Shows a recording with its decoded states (paper Fig. 8), the posterior
    probabilities (Fig. 10), what the states reproduce (Fig. 9), the keyword
    table, each keyword's motion next to its occurrences (Figs. 11-13), the
    EM log-likelihood and the state durations.
    """
    from .report import write_report

    console = Console(quiet=quiet)
    with console.status("Drawing the report", spinner="dots"):
        path = write_report(model_dir, out, session=session, max_keywords=max_keywords)
    console.print(f"Wrote {path}.")


# --------------------------------------------------------------------------- formats


@app.command()
def formats() -> None:
    """List the input formats the readers understand."""
    from .readers import available_formats

    table = Table(title="Input formats (--format NAME; guessed from the file name otherwise)")
    for col in ("name", "suffixes", "what", "needs"):
        table.add_column(col)
    for spec in available_formats():
        table.add_row(
            spec.name,
            " ".join(spec.extensions),
            spec.description,
            escape(f'pip install "keymotion[{spec.extra}]"') if spec.extra else "-",
        )
    Console().print(table)


# --------------------------------------------------------------------------- example, demo


@app.command()
def example(
    seed: int = typer.Option(0, help="Seed of the synthetic sessions and of EM."),
    states: int = typer.Option(10, help="Number of SARM states (paper: 10)."),
    iters: int = typer.Option(5, help="EM iterations (paper: 5)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
) -> None:
    """Run the learning pipeline on built-in synthetic sessions and print the keywords.

    The sessions follow the paper's experiment (SPEC §1): 21 sessions of 20 s at
    25 Hz, sessions 1–7 repeat an up-down motion, 8–14 a square, 15–21 mix both
    with meaningless moves. The settings are the paper's unless you change them.
    """
    console = Console()
    data = make_motif_sessions(random_state=seed)
    t0 = time.perf_counter()
    learner = KeyMotionLearner(
        n_states=states, n_iter=iters, random_state=seed, progress=not quiet
    ).fit(data.sessions)
    elapsed = time.perf_counter() - t0
    n_frames = sum(len(X) for X in data.sessions)
    console.print(
        f"[bold]keymotion[/] learned from {len(data.sessions)} sessions ({n_frames} frames) "
        f"in {elapsed:.1f} s: {states} states, {iters} EM iterations, "
        f"log-likelihood {learner.model_.loglik_history_[-1]:.1f}"
    )
    table = Table(
        title=f"{len(learner.keywords_)} keywords (UB 0.9, MA 2, F_max 0.4, score_min -0.5)"
    )
    for col in ("keyword", "DF1", "DF2", "score", "occurrences", "frames", "planted motion"):
        table.add_column(col, justify="left" if col in ("keyword", "planted motion") else "right")
    for kw in learner.keywords_:
        entry = learner.extraction_.wordlist[learner.read_as(kw)]
        occ = learner.occurrences_[kw]
        motion = learner.motions_[kw]
        # Ground truth is used only here, to show what each keyword covers.
        labels = np.concatenate([data.labels[o.session][o.start : o.stop] for o in occ])
        shares = {name: float(np.mean(labels == k)) for k, name in enumerate(data.names)}
        best = max(shares, key=lambda name: shares[name]) if shares else None
        cover = f"{best} ({shares[best]:.0%} of frames)" if best and shares[best] > 0 else "-"
        table.add_row(
            str(list(kw)),
            str(entry.df1),
            str(entry.df2),
            f"{entry.score:.3f}",
            str(len(occ)),
            str(len(motion.trajectory)),
            cover,
        )
    console.print(table)


@app.command()
def demo(
    out: Path = typer.Option(Path("keymotion-demo"), help="Folder for the result files."),
    seed: int = typer.Option(0, help="Seed of the simulated person and of EM."),
    method: str = typer.Option(
        "keymotion",
        help="'keymotion' (keymotion's method for positions, --method keymotion-positions "
        "of learn: learned transitions, 50 EM iterations, 3 restarts, MDL chunker, "
        "occurrences trimmed, repeats joined; contingency filter against idle behaviour) "
        "or 'paper' (the paper's pipeline and filter, SPEC).",
    ),
    states: int | None = typer.Option(None, help="Number of SARM states. (default: 10)"),
    iters: int | None = typer.Option(
        None, help="EM iterations. (default: 50; 5 with --method paper)"
    ),
    n_init: int | None = typer.Option(
        None, "--n-init", help="EM restarts; the best is kept. (default: 3; 1 with paper)"
    ),
    ub: float = typer.Option(0.9, help="Extractor upper bound UB (paper: 0.9)."),
    ma: int = typer.Option(2, help="Extractor minimum appearance MA (paper: 2)."),
    fmax: float = typer.Option(0.4, help="Extractor F_max (paper: 0.4)."),
    score_min: float = typer.Option(-0.5, "--score-min", help="Extractor score_min (-0.5)."),
    demos: int = typer.Option(5, help="Demonstrations per keyword (paper: 5)."),
    confirm: int | None = typer.Option(
        None,
        "--confirm",
        help="Demonstrations per kept keyword in a confirmation round, with new idle windows: "
        "a keyword stays kept only if the filter keeps it again on these trials. 0: one round, "
        "as the paper. (default: 5; 0 with --method paper)",
    ),
    idle: int | None = typer.Option(
        None,
        "--idle",
        help="Idle windows recorded per round (what the person does when nothing is shown), "
        "the baseline keymotion's filter compares reactions with. (default: 20; none with "
        "--method paper, whose filter does not use them)",
    ),
    practice: int | None = typer.Option(
        None,
        "--practice",
        help="Rehearsals of each keyword's motion before its first demonstration: the robot "
        "corrects its command by what its execution missed (iterative learning control), so "
        "quick strokes its smoothing flattens come out. 0: the motion as it is, as the paper. "
        "(default: 2; 0 with --method paper)",
    ),
    practice_gain: float | None = typer.Option(
        None,
        "--practice-gain",
        help="The practice's learning gain, in (0, 2): each rehearsal corrects the command by "
        "this many times what the execution missed; 1 is the textbook update. Above 1 a "
        "robot that smooths quick strokes away catches them in fewer rehearsals (docs/demo.md, "
        "'The exemplar averaged'). (default: 1.5; 1 with --method paper)",
    ),
    average_exemplar: bool | None = typer.Option(
        None,
        "--average-exemplar/--no-average-exemplar",
        help="The robot performs the DTW average of a key motion's occurrences, scaled to "
        "its medoid's size, instead of the one recorded medoid, as learn --average-exemplar. "
        "(default: yes; no with --method paper, whose robot performs the AR rollout)",
    ),
    rest_anchor: float | None = typer.Option(
        None,
        "--rest-anchor",
        metavar="SECONDS",
        help="Fit and read the states on the hand's positions relative to where it rests, "
        "anchored at still runs of at least SECONDS (e.g. 1), as learn --rest-anchor: for "
        "small quick gestures (docs/demo.md, 'Small quick motions'). (default: unset)",
    ),
    vocabulary: str = typer.Option(
        "paper",
        help="Simulated person's motions: 'paper' (up-down, square), 'alternative' (wave, "
        "triangle), 'held-out' (beckon, circle), 'fourth' (zigzag, figure-eight), 'fifth' "
        "(chop, stir), 'sixth' (ell, rock) or 'seventh' (push, zed); or a TOML, JSON or YAML "
        "file of gestures of your own, with how the person moves (docs/cli.md, 'A simulated "
        "person of your own').",
    ),
    report: bool = typer.Option(
        True, "--report/--no-report", help="Write report.html (needs matplotlib)."
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
) -> None:
    """Run the paper's experiment with a simulated person and robot; write the results.

    Records 21 sessions of unsegmented 3-D hand motion from a simulated person
    (1-7 up-down, 8-14 square, 15-21 mixed with meaningless motions), learns
    key motions, demonstrates each keyword through a simulated robot, filters
    them by the person's reactions and learns the responses (role reversal).
    Writes OUT/keywords.json and OUT/interaction.json, and the model folder
    (model.json, model.npz, documents.json, frames.csv, report.html) that the
    other commands read.
    """
    from .experiment import run_experiment
    from .io import SessionInfo, interaction_record, write_json
    from .reactions import ContingencyRule
    from .tutor import person_mapping

    if method not in ("keymotion", "paper"):
        raise InvalidInputError(
            f"--method must be 'keymotion' or 'paper', got {method!r}; the demo's data are "
            "hand positions, so 'keymotion' already runs keymotion-positions."
        )
    tutor = _simulated_person(vocabulary)
    # How often the person deems their own performances their gestures: the filter's
    # ground truth means little where the judge cannot recognise a gesture.
    recognised = tutor.self_recognition(np.random.default_rng(seed), SELF_RECOGNITION_TRIALS)
    # The tutor's data are hand positions: keymotion's method for positions (occurrences
    # trimmed to the movement, repetitions that are one movement joined).
    settings = method_settings("keymotion-positions" if method == "keymotion" else method)
    given = {"n_states": states, "n_iter": iters, "n_init": n_init}
    settings.update({k: v for k, v in given.items() if v is not None})
    if average_exemplar is not None:
        if average_exemplar and settings["perform"] != "exemplar":
            raise InvalidInputError(
                "--average-exemplar averages the occurrences the robot performs as an "
                f"exemplar; --method {method} performs the AR rollout. Use --method keymotion "
                "or leave --average-exemplar out."
            )
        settings["average_exemplar"] = average_exemplar
    settings["rest_anchor"] = _rest_anchor_frames(rest_anchor, tutor.rate)
    states, iters = settings["n_states"], settings["n_iter"]
    console = Console()
    # The paper keeps a keyword when any keyword is recognised in most reactions (SPEC R3);
    # keymotion compares reactions with what the person does when nothing is shown.
    rule = ContingencyRule() if method == "keymotion" else None
    if confirm is None:
        confirm = 5 if method == "keymotion" else 0
    if idle is not None and (rule is None or idle < 1):
        raise InvalidInputError(
            f"--idle {idle} asks for idle windows; they are the baseline of keymotion's "
            "contingency filter, so give --idle 1 or more with --method keymotion (the paper's "
            "filter, --method paper, uses none)."
        )
    n_idle = (20 if idle is None else idle) if rule is not None else 0
    if practice is None:
        practice = 2 if method == "keymotion" else 0
    if practice_gain is None:
        practice_gain = 1.5 if method == "keymotion" else 1.0
    if practice < 0:
        raise InvalidInputError(f"--practice must be 0 or more (0: no rehearsal), got {practice}.")
    if not 0.0 < practice_gain < 2.0:
        raise InvalidInputError(
            f"--practice-gain must lie in (0, 2) (1: the textbook update), got {practice_gain}."
        )
    t0 = time.perf_counter()
    res = run_experiment(
        seed=seed,
        tutor=tutor,
        n_demos=demos,
        rule=rule,
        n_baseline=n_idle,
        n_confirm=confirm,
        practice=practice,
        practice_gain=practice_gain,
        progress=not quiet,
        ub=ub,
        ma=ma,
        fmax=fmax,
        score_min=score_min,
        **settings,
    )
    elapsed = time.perf_counter() - t0
    names = [f"session-{i + 1:02d}" for i in range(len(res.recordings))]
    inter = res.interaction
    paths = _write_results(
        out,
        res.learner,
        names=names,
        data=[r.X for r in res.recordings],
        channels=("x", "y", "z"),
        rate=tutor.rate,
        units="mm",
        sessions=[
            SessionInfo(n, r.n_frames, 0, r.n_frames)
            for n, r in zip(names, res.recordings, strict=True)
        ],
        reader={},
        kept=inter.kept,
    )
    kw_path = out / "keywords.json"
    record = interaction_record(inter)
    record["person"] = {
        "vocabulary": vocabulary,
        **person_mapping(tutor),
        "self_recognition": recognised,
    }
    record["ground_truth"] = {
        "judged": {letters_key(k): v for k, v in res.judged.items()},
        "kept_exactly_meaningful": res.kept_exactly_meaningful,
        "motif_set_f1": res.motif.f1,
    }
    in_path = write_json(out / "interaction.json", record)
    if report:
        _report(out, None, 12, console, quiet, paths)

    n_frames = sum(r.n_frames for r in res.recordings)
    console.print(
        f"[bold]keymotion demo[/] (seed {seed}): {len(res.recordings)} sessions, {n_frames} "
        f"frames at {tutor.rate:g} Hz; {states} states, {iters} EM iterations; "
        f"{len(res.learner.keywords_)} keywords; {demos} demonstrations each"
        f"{f', {confirm} more for each kept one' if confirm else ''}"
        f"{_practised(practice, practice_gain)}; {elapsed:.1f} s"
    )
    for name, share in recognised.items():
        if share < SELF_RECOGNITION_LOW:
            console.print(
                f"[yellow]warning:[/] the simulated person deems only "
                f"{round(share * SELF_RECOGNITION_TRIALS)} of {SELF_RECOGNITION_TRIALS} of their "
                f"own {name!r} performances a {name!r}, so the robot can hardly earn an answer "
                "to it: make the gesture larger, or give the person steadier via-points "
                f"(person.via_jitter_mm, now {tutor.via_jitter_mm:g} mm) or a more tolerant "
                f"judge (person.max_distance, now {tutor.max_distance:g} of the gesture's size)."
            )
    _noise_floor_line(console, res.learner)
    _rest_anchor_line(console, res.learner, tutor.rate)
    _rest_line(console, res.learner, tutor.rate)
    table = Table(title="Keywords and the person's reactions")
    for col in (
        "keyword",
        "DF1",
        "DF2",
        "score",
        "occurrences",
        "reactions",
        *(("confirmation",) if confirm else ()),
        "filter",
        "person sees",
    ):
        table.add_column(
            col, justify="left" if col in ("keyword", "filter", "person sees") else "right"
        )
    for kw in res.learner.keywords_:
        entry = res.learner.extraction_.wordlist[res.learner.read_as(kw)]
        ev = inter.evidence[kw]
        table.add_row(
            str(list(kw)),
            str(entry.df1),
            str(entry.df2),
            f"{entry.score:.3f}",
            str(len(res.learner.occurrences_[kw])),
            f"{ev.n_positive}/{ev.n_trials}",
            *((_confirmation(inter, kw),) if confirm else ()),
            "[green]kept[/]" if kw in inter.kept else "[dim]dropped[/]",
            res.judged[kw] or "-",
        )
    console.print(table)
    for a, r in inter.responses.items():
        console.print(
            f"  role reversal: when the person shows {list(a)}, the robot answers {list(r)}"
        )
    if not inter.responses:
        console.print("  role reversal: no kept keyword drew a recognised reaction.")
    console.print(
        f"Scored against the simulated person's ground truth: motif-set F1 {res.motif.f1:.2f}; "
        f"kept exactly the motions the person finds meaningful: "
        f"{'yes' if res.kept_exactly_meaningful else 'no'} "
        f"({len(inter.kept)} kept, {len(res.meaningful)} meaningful)."
    )
    console.print(f"Wrote {kw_path}, {in_path} and the model folder {out}.")


#: Performances of each meaningful gesture ``keymotion demo`` has the person judge, and the
#: share under which it warns (:meth:`keymotion.tutor.SimulatedTutor.self_recognition`).
SELF_RECOGNITION_TRIALS = 50
SELF_RECOGNITION_LOW = 0.9


def _simulated_person(vocabulary: str) -> SimulatedTutor:
    """The demo's person: a built-in vocabulary by name, or one from a file of gestures."""
    from .tutor import VOCABULARIES, SimulatedTutor

    if vocabulary in VOCABULARIES:
        return SimulatedTutor(vocabulary=VOCABULARIES[vocabulary]())
    if Path(vocabulary).suffix.lower() not in VOCABULARY_FILES:
        raise InvalidInputError(
            f"--vocabulary must be one of {sorted(VOCABULARIES)} or a file of gestures "
            f"ending in {', '.join(VOCABULARY_FILES)}, got {vocabulary!r}."
        )
    return read_person(vocabulary)


def _practised(updates: int, gain: float) -> str:
    """The demo summary's words for the robot's practice ("" without)."""
    if not updates:
        return ""
    return f", each practised first ({updates} updates{f', gain {gain:g}' if gain != 1.0 else ''})"


def _confirmation(result: RoleReversalResult, keyword: tuple[int, ...]) -> str:
    """The demo table's confirmation cell: reactions in the confirmation round, "-" if none."""
    ev = result.confirmation_evidence.get(keyword)
    return "-" if ev is None else f"{ev.n_positive}/{ev.n_trials}"


# --------------------------------------------------------------------------- entry point


def _error(message: str) -> None:
    """One line on stderr: messages quoting a parser (YAML, ezc3d) may span several."""
    print(f"keymotion: error: {' '.join(message.split())}", file=sys.stderr)


def _register_evaluate() -> None:
    from .evaluate import evaluate

    app.command("evaluate")(evaluate)


_register_evaluate()


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``keymotion`` console script; returns the exit code.

    User errors (:class:`keymotion.errors.KeymotionError`, and files that
    cannot be read or written) become one line on stderr and exit code 2,
    never a traceback; usage errors also exit with 2.
    """
    try:
        app(args=argv, prog_name="keymotion")
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    except KeymotionError as exc:
        _error(str(exc))
        return 2
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        _error(f"{where}{exc.strerror or exc}")
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
