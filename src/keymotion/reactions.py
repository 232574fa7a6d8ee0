"""Keyword-selection filter and role-reversal response table (SPEC §6, paper §2.4).

After the robot demonstrates a keyword, it watches the person's reaction and
recognises the keywords in it (R1). A demonstration is a *positive trial* when
the reaction contains a keyword (R2). Keywords that draw positive trials often
enough are kept (R3); the others are dropped. From the positive trials the
robot also learns which reaction answers which action (R4), and so can later
answer the person's key motion as the person answered its own: role reversal.

The decision rule is pluggable: :class:`MajorityRule` is SPEC R3 (more than half
of the trials positive), :class:`BetaBernoulliRule` a Bayesian alternative that
accounts for how few trials there are, and :class:`ContingencyRule` asks whether
key motions follow the robot's demonstration more often than they appear when
the robot shows nothing (a baseline the loop records), which is what the
paper's "contingency" means.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

from ._types import Letters
from .documents import inside
from .errors import InvalidInputError

__all__ = [
    "Baseline",
    "BetaBernoulliRule",
    "ContingencyRule",
    "Evidence",
    "FilterRule",
    "MajorityRule",
    "Trial",
    "collect_evidence",
    "performed_keywords",
    "response_table",
    "select_keywords",
]


@dataclass(frozen=True)
class Trial:
    """One demonstration and the reaction it drew.

    Attributes
    ----------
    action : tuple of int
        The keyword the robot demonstrated.
    recognized : tuple of tuple of int
        Distinct keywords recognised in the reaction, in order of first appearance (R1).
    """

    action: Letters
    recognized: tuple[Letters, ...]

    @property
    def positive(self) -> bool:
        """SPEC R2: a trial is positive iff something was recognised."""
        return bool(self.recognized)


@dataclass(frozen=True)
class Evidence:
    """What the demonstrations of one keyword drew.

    Attributes
    ----------
    action : tuple of int
    n_trials : int
    n_positive : int
        Trials whose reaction contained a keyword.
    responses : dict keyword -> int
        In how many positive trials each keyword was recognised (R4's ``count(a, r)``).
    """

    action: Letters
    n_trials: int
    n_positive: int
    responses: Mapping[Letters, int] = field(default_factory=dict)

    @property
    def rate(self) -> float:
        """Share of positive trials, ``n_positive / n_trials``."""
        return self.n_positive / self.n_trials if self.n_trials else 0.0


@dataclass(frozen=True)
class Baseline:
    """Keywords recognised in windows where the robot showed nothing.

    Attributes
    ----------
    n_windows : int
    n_positive : int
        Windows in which some keyword was recognised.
    counts : dict keyword -> int
        In how many windows each keyword was recognised.
    """

    n_windows: int
    n_positive: int
    counts: Mapping[Letters, int] = field(default_factory=dict)

    @classmethod
    def from_windows(
        cls, recognized: Iterable[Sequence[Letters]], keywords: Iterable[Letters] | None = None
    ) -> Baseline:
        """Count from the recognised keywords of each idle window.

        With ``keywords``, a window counts for every keyword it performs
        (:func:`performed_keywords`), as :func:`collect_evidence` counts trials.
        """
        candidates = None if keywords is None else [tuple(k) for k in keywords]
        windows = [
            set(map(tuple, w)) if candidates is None else set(performed_keywords(w, candidates))
            for w in recognized
        ]
        counts: Counter[Letters] = Counter()
        for w in windows:
            counts.update(w)
        return cls(len(windows), sum(1 for w in windows if w), dict(counts))


class FilterRule(Protocol):
    """Decides from the evidence whether a keyword is kept."""

    def keep(self, evidence: Evidence, baseline: Baseline | None = None) -> bool:
        """True to keep the keyword."""
        ...


@dataclass(frozen=True)
class MajorityRule:
    """SPEC R3: keep iff ``n_positive / n_trials > threshold`` (default 0.5: 3 of 5)."""

    threshold: float = 0.5

    def __post_init__(self) -> None:
        if not 0.0 <= self.threshold < 1.0:
            raise InvalidInputError(f"threshold must be in [0, 1), got {self.threshold!r}.")

    def keep(self, evidence: Evidence, baseline: Baseline | None = None) -> bool:
        return evidence.n_trials > 0 and evidence.rate > self.threshold


@dataclass(frozen=True)
class BetaBernoulliRule:
    """Keep iff the posterior probability that the response rate exceeds ``rate`` is high.

    Each demonstration is a Bernoulli trial with unknown response probability
    ``theta``; with a Beta(``a``, ``b``) prior the posterior after ``k`` positives
    in ``n`` trials is Beta(``a + k``, ``b + n - k``). The keyword is kept iff
    ``Pr(theta > rate | data) >= credibility``. With the uniform prior, ``rate``
    0.5 and ``credibility`` 0.8, five trials need four positives (0.89), where the
    majority rule takes three (0.66).
    """

    rate: float = 0.5
    credibility: float = 0.8
    a: float = 1.0
    b: float = 1.0

    def __post_init__(self) -> None:
        if not 0.0 < self.rate < 1.0:
            raise InvalidInputError(f"rate must be in (0, 1), got {self.rate!r}.")
        if not 0.0 < self.credibility < 1.0:
            raise InvalidInputError(f"credibility must be in (0, 1), got {self.credibility!r}.")
        if self.a <= 0 or self.b <= 0:
            raise InvalidInputError(
                f"Beta prior parameters must be > 0, got a={self.a!r}, b={self.b!r}."
            )

    def posterior_probability(self, evidence: Evidence) -> float:
        """``Pr(theta > rate | k positives in n trials)``."""
        k, n = evidence.n_positive, evidence.n_trials
        from scipy import stats  # heavy import (~1 s), only when this rule is used

        return float(stats.beta.sf(self.rate, self.a + k, self.b + n - k))

    def keep(self, evidence: Evidence, baseline: Baseline | None = None) -> bool:
        return self.posterior_probability(evidence) >= self.credibility


@dataclass(frozen=True)
class ContingencyRule:
    """Keep a keyword iff some key motion answers it more often than it occurs by itself.

    For demonstrated keyword ``a`` and every recognised response ``r``, compare
    how often ``r`` was recognised after ``a`` (``count(a, r)`` of ``n_a``
    trials) with how often ``r`` appears in the baseline windows, where the
    robot showed nothing (``b_r`` of ``n_0``). The keyword is kept iff for some
    ``r`` a one-sided Fisher exact test rejects "no more frequent than at
    baseline" at level ``alpha``. A keyword that is "recognised" in plain rest
    is frequent at baseline too, so it earns nothing.

    With ``against="idle+others"`` the response must also be specific to
    ``a``: more frequent after ``a`` than after the *other* demonstrated
    keywords (their trials pooled, ``c_r`` of ``n_rest``), by the same test.
    A person can behave a little differently after any demonstration than
    when idle (a rest word recognised more often, say), and that difference is
    then shared by every action. Both tests must reject at ``alpha``, an
    intersection-union test (Berger 1982), so the level stays ``alpha``
    without a correction. When only one keyword was demonstrated there are no
    others and only the idle test is made. ``against="idle"`` (default) is the
    idle test alone. The specificity test assumes that most other demonstrated
    keywords are meaningless: if the person answers several meaningful actions
    with the same response (the paper's protocol) and few keywords were
    demonstrated, it drops meaningful ones (docs/demo.md).

    With ``inside`` (default), :func:`keymotion.interaction.role_reversal`
    counts a response ``r`` in every trial and idle window whose recognised
    keywords *perform* it (:func:`performed_keywords`): ``r`` itself, or a
    longer keyword with ``r``'s letters inside. One answer read as a keyword
    in some reactions and as a longer spelling around it in others is then
    counted as often as it was given, after the demonstration and at baseline
    alike, so the test stays exact (docs/demo.md, "Performed as an
    exemplar"). ``inside=False`` counts only the keywords recognised.

    Needs a baseline: run :func:`keymotion.interaction.role_reversal` with
    ``n_baseline > 0``.
    """

    alpha: float = 0.05
    against: str = "idle"
    inside: bool = True

    def __post_init__(self) -> None:
        if not 0.0 < self.alpha < 1.0:
            raise InvalidInputError(f"alpha must be in (0, 1), got {self.alpha!r}.")
        if not isinstance(self.inside, bool):
            raise InvalidInputError(f"inside must be True or False, got {self.inside!r}.")
        if self.against not in ("idle", "idle+others"):
            raise InvalidInputError(
                f"against must be 'idle' or 'idle+others', got {self.against!r}."
            )

    def p_values(self, evidence: Evidence, baseline: Baseline) -> dict[Letters, float]:
        """One-sided Fisher p-value per recognised response ``r``, against the idle windows."""
        return {
            r: _fisher_greater(k, evidence.n_trials, baseline.counts.get(r, 0), baseline.n_windows)
            for r, k in evidence.responses.items()
        }

    def p_values_others(
        self, evidence: Evidence, others: Sequence[Evidence]
    ) -> dict[Letters, float]:
        """One-sided Fisher p-value per response ``r``, against the other keywords' trials."""
        n_rest = sum(o.n_trials for o in others)
        return {
            r: _fisher_greater(
                k, evidence.n_trials, sum(o.responses.get(r, 0) for o in others), n_rest
            )
            for r, k in evidence.responses.items()
        }

    def keep(
        self,
        evidence: Evidence,
        baseline: Baseline | None = None,
        others: Sequence[Evidence] = (),
    ) -> bool:
        """Whether some response is contingent on ``evidence.action`` (class docstring).

        ``others`` are the other demonstrated keywords' evidence
        (:func:`select_keywords` passes them).
        """
        if baseline is None or baseline.n_windows == 0:
            raise InvalidInputError(
                "ContingencyRule needs baseline windows; call role_reversal(..., "
                "n_baseline=10) with a tutor that has an idle(rng) method."
            )
        idle = self.p_values(evidence, baseline)
        rest = [o for o in others if o.action != evidence.action]
        if self.against == "idle" or not rest:
            return any(p <= self.alpha for p in idle.values())
        specific = self.p_values_others(evidence, rest)
        return any(idle[r] <= self.alpha and specific[r] <= self.alpha for r in idle)


def _fisher_greater(k: int, n: int, b: int, m: int) -> float:
    """One-sided Fisher exact p-value of ``k`` of ``n`` being more than ``b`` of ``m``."""
    from scipy import stats  # heavy import (~1 s), only when a contingency rule is used

    table = [[k, n - k], [b, m - b]]
    return float(stats.fisher_exact(table, alternative="greater").pvalue)


def performed_keywords(
    recognized: Sequence[Letters], keywords: Iterable[Letters]
) -> tuple[Letters, ...]:
    """The keywords a reaction performs: those recognised, and those inside one.

    A keyword's letters are the regimes of its motion, so a recognised keyword
    whose letters hold another keyword's as a contiguous run performs that one
    too: an answer read once as the two-letter ``(2, 0)`` and once as
    ``(1, 0, 2, 0, 2, 0)`` performs ``(2, 0)`` both times.

    Parameters
    ----------
    recognized : sequence of tuple of int
        The keywords recognised in one reaction (or idle window).
    keywords : iterable of tuple of int
        Every keyword that could be an answer (the learner's ``keywords_``).

    Returns
    -------
    tuple of tuple of int
        The recognised keywords in their order, then the other ``keywords``
        inside one of them, in ``keywords`` order; each once.

    Examples
    --------
    >>> performed_keywords([(1, 0, 2, 0, 2, 0)], [(2, 0), (1, 0), (0, 3), (1, 0, 2, 0, 2, 0)])
    ((1, 0, 2, 0, 2, 0), (2, 0), (1, 0))
    """
    seen = tuple(dict.fromkeys(tuple(r) for r in recognized))
    others = (tuple(k) for k in keywords)
    held = (k for k in others if k not in seen and any(inside(k, r) for r in seen))
    return seen + tuple(dict.fromkeys(held))


def collect_evidence(
    trials: Iterable[Trial], keywords: Iterable[Letters] | None = None
) -> dict[Letters, Evidence]:
    """Count, per demonstrated keyword, its trials, positives and recognised responses.

    With ``keywords``, a trial's responses are every keyword its reaction
    performs (:func:`performed_keywords`), not only those recognised; whether
    a trial is positive does not change. Returns the keywords in order of
    first demonstration.
    """
    candidates = None if keywords is None else [tuple(k) for k in keywords]
    n: Counter[Letters] = Counter()
    pos: Counter[Letters] = Counter()
    resp: dict[Letters, Counter[Letters]] = {}
    for trial in trials:
        a = tuple(trial.action)
        n[a] += 1
        resp.setdefault(a, Counter())
        if trial.positive:
            pos[a] += 1
            answers = (
                trial.recognized
                if candidates is None
                else performed_keywords(trial.recognized, candidates)
            )
            resp[a].update(set(answers))  # every distinct r once per trial (R4)
    return {
        a: Evidence(a, n[a], pos[a], dict(sorted(resp[a].items(), key=lambda kv: (-kv[1], kv[0]))))
        for a in n
    }


def select_keywords(
    evidence: Mapping[Letters, Evidence],
    rule: FilterRule | None = None,
    baseline: Baseline | None = None,
) -> tuple[tuple[Letters, ...], tuple[Letters, ...]]:
    """Split demonstrated keywords into (kept, dropped) with ``rule`` (default SPEC R3).

    A :class:`ContingencyRule` also gets the other keywords' evidence.
    """
    rule = MajorityRule() if rule is None else rule
    if isinstance(rule, ContingencyRule):
        everything = list(evidence.values())
        kept = tuple(a for a, ev in evidence.items() if rule.keep(ev, baseline, others=everything))
    else:
        kept = tuple(a for a, ev in evidence.items() if rule.keep(ev, baseline))
    dropped = tuple(a for a in evidence if a not in kept)
    return kept, dropped


def response_table(
    evidence: Mapping[Letters, Evidence],
    actions: Sequence[Letters] | None = None,
    baseline: Baseline | None = None,
) -> dict[Letters, Letters]:
    """SPEC R4: ``response(a) = argmax_r count(a, r)``, ties to the smallest tuple.

    With a ``baseline`` (idle windows of the person), the response is instead the
    reaction keyword most *contingent* on the action: the largest excess
    ``count(a, r) / n_trials(a) - count_idle(r) / n_windows`` over what the person
    does when nothing is shown, among those with a positive excess. This keeps a
    keyword that the person performs all the time (a rest posture, say) from
    becoming the answer to everything.

    Parameters
    ----------
    evidence : mapping from :func:`collect_evidence`
    actions : keywords to build the table for (default: all with a positive trial),
        e.g. only the kept ones.
    baseline : Baseline, optional
        Recognitions in idle windows; None gives SPEC R4 exactly.

    Returns
    -------
    dict action -> response keyword
        Actions that never drew a recognised reaction (or, with a baseline, none
        above the idle rate) have no entry.
    """
    table = {}
    for a in evidence if actions is None else actions:
        ev = evidence.get(a)
        if ev is None or not ev.responses:
            continue
        counts = ev.responses
        if baseline is None or baseline.n_windows == 0:
            table[a] = min(counts, key=lambda r: (-counts[r], r))
            continue
        excess = {
            r: k / ev.n_trials - baseline.counts.get(r, 0) / baseline.n_windows
            for r, k in counts.items()
        }
        best = min(excess, key=lambda r: (-excess[r], r))
        if excess[best] > 0:
            table[a] = best
    return table
