"""Choosing the number of hidden states (the paper set it by hand, §4).

Two criteria, both computed with restarts:

* **BIC**: ``-2 log L + k log N`` on the training sessions, with ``k`` the
  number of free parameters and ``N`` the number of modelled frames.
* **Held-out log-likelihood**: sessions are split into folds (default: one
  session per fold, i.e. leave-one-session-out, when there are at most 10
  sessions; else 5 folds); each fold is scored under the model fitted on the
  others. Reported per modelled frame; higher is better.

:func:`select_n_states` returns the whole curve so users can see what was
picked from (``keymotion learn --states auto`` prints it).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ._types import FloatArray
from .errors import InvalidInputError
from .sarm import SARM

__all__ = ["StateSelection", "n_parameters", "select_n_states"]


@dataclass(frozen=True)
class StateSelection:
    """The curve a number of states was picked from.

    Attributes
    ----------
    candidates : tuple of int
    bic : ndarray, shape (n_candidates,)
        Lower is better.
    heldout : ndarray, shape (n_candidates,) or None
        Held-out log-likelihood per modelled frame; higher is better.
    criterion : str
    best : int
        The chosen number of states.
    """

    candidates: tuple[int, ...]
    bic: FloatArray
    heldout: FloatArray | None
    criterion: str
    best: int

    @property
    def at_largest(self) -> bool:
        """Whether the pick is the largest candidate of several: the curve may still improve."""
        return len(self.candidates) > 1 and self.best == max(self.candidates)

    def table(self) -> str:
        """The curve as a Markdown table."""
        lines = ["| states | BIC | held-out log-lik / frame |", "|---|---|---|"]
        for i, m in enumerate(self.candidates):
            h = "" if self.heldout is None else f"{self.heldout[i]:.4f}"
            mark = " **<-**" if m == self.best else ""
            lines.append(f"| {m}{mark} | {self.bic[i]:.1f} | {h} |")
        return "\n".join(lines)


def n_parameters(model: SARM) -> int:
    """Free parameters of a fitted SARM (for BIC).

    Per state ``D*K`` regression weights and ``D(D+1)/2`` covariance entries;
    plus ``M(M-1)`` transitions if learned and ``M-1`` initial probabilities if
    learned.
    """
    p = model.params_
    M, D, K = p.A.shape
    k = M * (D * K + D * (D + 1) // 2)
    if model.fit_transitions:
        k += M * (M - 1)
    if model.fit_pi:
        k += M - 1
    return k


def _folds(n_sessions: int, n_folds: int | None) -> list[np.ndarray]:
    if n_folds is None:
        n_folds = n_sessions if n_sessions <= 10 else 5
    if not 2 <= n_folds <= n_sessions:
        raise InvalidInputError(
            f"n_folds must be between 2 and the number of sessions ({n_sessions}), got "
            f"{n_folds}. Held-out selection needs at least 2 sessions."
        )
    return [np.arange(f, n_sessions, n_folds) for f in range(n_folds)]


def select_n_states(
    sessions: Sequence[FloatArray],
    candidates: Sequence[int] = tuple(range(2, 13)),
    *,
    criterion: Literal["bic", "heldout"] = "heldout",
    n_folds: int | None = None,
    random_state: int | None = 0,
    **sarm_kwargs: Any,
) -> StateSelection:
    """Fit SARMs over ``candidates`` numbers of states and pick one.

    Parameters
    ----------
    sessions : list of ndarray, each (T_i, D)
    candidates : numbers of states to try
    criterion : {"heldout", "bic"}
        "heldout" picks the highest held-out log-likelihood per frame; "bic"
        the lowest BIC. Both curves are computed when there are >= 2 sessions.
    n_folds : folds over sessions for "heldout" (default: leave-one-session-out
        up to 10 sessions, else 5)
    random_state : seed of every fit
    **sarm_kwargs : passed to :class:`SARM` (e.g. ``n_iter=30, n_init=3``)

    Returns
    -------
    StateSelection
    """
    cands = tuple(int(m) for m in candidates)
    if not cands or min(cands) < 1:
        raise InvalidInputError(f"candidates must be integers >= 1, got {list(candidates)}.")
    if criterion not in ("bic", "heldout"):
        raise InvalidInputError(f"criterion must be 'bic' or 'heldout', got {criterion!r}.")
    sessions = list(sessions)
    bic = np.empty(len(cands))
    heldout = np.empty(len(cands)) if len(sessions) >= 2 else None
    if criterion == "heldout" and heldout is None:
        raise InvalidInputError(
            "criterion='heldout' needs at least 2 sessions; use criterion='bic'."
        )
    folds = _folds(len(sessions), n_folds) if heldout is not None else []
    for i, m in enumerate(cands):
        model = SARM(n_states=m, random_state=random_state, **sarm_kwargs).fit(sessions)
        n = sum(len(X) - model.order for X in sessions)
        bic[i] = -2 * model.loglik_history_[-1] + n_parameters(model) * np.log(n)
        if heldout is not None:
            total, frames = 0.0, 0
            for test in folds:
                train = [X for k, X in enumerate(sessions) if k not in set(test.tolist())]
                fold_model = SARM(n_states=m, random_state=random_state, **sarm_kwargs)
                fold_model.fit(train)
                held = [sessions[k] for k in test]
                total += fold_model.score(held)
                frames += sum(len(X) - fold_model.order for X in held)
            heldout[i] = total / frames
    if criterion == "bic":
        best = cands[int(np.argmin(bic))]
    else:
        assert heldout is not None
        best = cands[int(np.argmax(heldout))]
    return StateSelection(cands, bic, heldout, criterion, best)
