"""The paper's experiment end to end, with a simulated person (what ``keymotion demo`` runs).

1. Record sessions from a :class:`~keymotion.tutor.SimulatedTutor` (paper: 21
   sessions of 20 s; 1–7 up-down, 8–14 square, 15–21 mixed with meaningless
   motions). The learner sees only the motion.
2. Learn: SARM -> documents -> keywords -> key motions.
3. Phase 3: demonstrate every keyword ``n_demos`` times through the robot,
   watch the tutor's reactions, filter, learn responses.
4. Score against the ground truth (only here): which keywords' motions the
   tutor itself deems meaningful, whether the filter kept exactly those, and
   how well keyword occurrences cover the planted repetitions (motif-set F1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._types import Letters
from .evaluation import MotifScore, Span, motif_set_score
from .interaction import Robot, RoleReversalResult, SmoothingRobot, role_reversal
from .pipeline import KeyMotionLearner
from .reactions import FilterRule
from .tutor import Recording, SimulatedTutor

__all__ = ["ExperimentResult", "run_experiment"]


@dataclass
class ExperimentResult:
    """Everything one run of the experiment produced, and its scores.

    Attributes
    ----------
    recordings : list of Recording
        The sessions, with ground truth.
    learner : KeyMotionLearner
    interaction : RoleReversalResult
    judged : dict keyword -> str or None
        What the tutor deems each keyword's executed motion to be (ground truth
        of the filter's task).
    motif : MotifScore
        Keyword occurrences against the planted meaningful repetitions.
    """

    recordings: list[Recording]
    learner: KeyMotionLearner
    interaction: RoleReversalResult
    judged: dict[Letters, str | None]
    motif: MotifScore
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def meaningful(self) -> tuple[Letters, ...]:
        """Keywords whose motion the tutor deems meaningful."""
        return tuple(k for k, v in self.judged.items() if v is not None)

    @property
    def kept_exactly_meaningful(self) -> bool:
        """Did the filter keep exactly the keywords the tutor deems meaningful?"""
        return set(self.interaction.kept) == set(self.meaningful)

    @property
    def motions_kept(self) -> tuple[str, ...]:
        """Meaningful motions represented among the kept keywords."""
        return tuple(sorted({n for k in self.interaction.kept if (n := self.judged[k])}))


def run_experiment(
    *,
    seed: int = 0,
    tutor: SimulatedTutor | None = None,
    robot: Robot | None = None,
    n_per_topic: int = 7,
    duration_s: float = 20.0,
    n_demos: int = 5,
    rule: FilterRule | None = None,
    n_baseline: int = 0,
    n_confirm: int = 0,
    practice: int = 0,
    practice_gain: float = 1.0,
    progress: bool = False,
    **learner_kwargs: Any,
) -> ExperimentResult:
    """Record, learn, interact and score: one run of the paper's experiment.

    Parameters
    ----------
    seed : int
        Seeds the tutor's sessions and reactions and the learner.
    tutor : SimulatedTutor, default SimulatedTutor() (paper vocabulary)
    robot : Robot, default SmoothingRobot()
    n_per_topic, duration_s : sessions per topic and their length (paper: 7, 20 s)
    n_demos : demonstrations per keyword (paper: 5)
    rule : keyword-selection rule (default SPEC R3)
    n_baseline : idle windows recorded for the rule (per round)
    n_confirm : demonstrations per kept keyword in a confirmation round (0: none); see
        :func:`keymotion.interaction.role_reversal`
    practice : rehearsals (iterative learning control) before a keyword's first
        demonstration (0: none, the paper); see :func:`keymotion.interaction.practise`
    practice_gain : the practice's learning gain, in (0, 2) (default 1); see
        :func:`keymotion.interaction.role_reversal`
    **learner_kwargs : passed to :class:`KeyMotionLearner` (paper defaults otherwise)
    """
    tutor = SimulatedTutor() if tutor is None else tutor
    robot = SmoothingRobot(rate=tutor.rate) if robot is None else robot
    rng = np.random.default_rng(seed)
    recordings = tutor.record_sessions(rng, n_per_topic=n_per_topic, duration_s=duration_s)
    learner_kwargs.setdefault("random_state", seed)
    learner = KeyMotionLearner(progress=progress, **learner_kwargs)
    learner.fit([r.X for r in recordings])
    interaction = role_reversal(
        learner,
        tutor,
        robot,
        n_demos=n_demos,
        rule=rule,
        n_baseline=n_baseline,
        n_confirm=n_confirm,
        practice=practice,
        practice_gain=practice_gain,
        random_state=rng,
    )
    # The ground truth of the filter: what the person makes of what the robot performs.
    judged = {k: tutor.judge(robot.execute(interaction.command(k))) for k in learner.keywords_}
    predicted = {
        k: [(o.session, o.start, o.stop) for o in occ] for k, occ in learner.occurrences_.items()
    }
    motif = motif_set_score(predicted, true_spans(recordings, tutor))
    return ExperimentResult(
        recordings, learner, interaction, judged, motif, settings=dict(seed=seed, **learner_kwargs)
    )


def true_spans(recordings: list[Recording], tutor: SimulatedTutor) -> dict[str, list[Span]]:
    """Planted repetitions of every meaningful gesture, as (session, start, stop)."""
    spans: dict[str, list[Span]] = {g: [] for g in tutor.vocabulary.meaningful_names}
    for s, rec in enumerate(recordings):
        for name, start, stop in rec.spans:
            if name in spans:
                spans[name].append((s, int(start), int(stop)))
    return spans
