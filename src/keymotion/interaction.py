"""The interaction loop of the paper's phase 3: demonstrate, watch, filter, answer (SPEC §6).

The loop only talks to two protocols, so a real robot and a live motion stream
plug in by implementing them:

* :class:`Tutor` — ``react(robot_motion, rng) -> reaction``: given the motion the
  robot just performed, ``(T, D)``, return what the person did in the
  observation window after it, ``(T', D)`` (paper: about 5 s). With a real
  person this method commands nothing: it records the motion-capture stream
  for the window and returns it (``rng`` may be ignored). ``idle(rng)`` —
  optional — records a window in which the robot showed nothing (the
  baseline that issue-6 contingency rules use).
* :class:`Robot` — ``execute(trajectory) -> executed``: send the target
  positions to the robot and return the positions it actually went through
  (what the person saw). :class:`SmoothingRobot` simulates the paper's robot,
  which followed target positions and smoothed them. With
  ``role_reversal(..., practice=N)`` the robot rehearses every key motion
  ``N + 1`` times before showing it and sends the command that its execution
  followed best (:func:`practise`, iterative learning control); with hardware
  the rehearsals are real executions, with no person to react.

Example with real hardware (sketch)::

    class MocapPerson:
        def __init__(self, stream, seconds=5.0):
            self.stream, self.seconds = stream, seconds
        def react(self, robot_motion, rng):
            return self.stream.record(self.seconds)          # (T', 3) hand positions, mm

    class MyArm:
        def execute(self, trajectory):
            self.driver.follow(trajectory, rate_hz=25)       # blocking
            return self.driver.last_measured_path()

    result = role_reversal(learner, MocapPerson(stream), robot=MyArm())
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from scipy import ndimage

from ._types import FloatArray, Letters
from .errors import InvalidInputError, InvalidTypeError
from .motion import KeyMotion
from .occurrences import Occurrence
from .pipeline import KeyMotionLearner
from .reactions import (
    Baseline,
    ContingencyRule,
    Evidence,
    FilterRule,
    MajorityRule,
    Trial,
    collect_evidence,
    response_table,
    select_keywords,
)

__all__ = [
    "Demonstration",
    "Response",
    "RoleReversalResult",
    "Robot",
    "SmoothingRobot",
    "Tutor",
    "practise",
    "recognize_reaction",
    "role_reversal",
    "tracking_error",
]


@runtime_checkable
class Tutor(Protocol):
    """The person the robot learns from."""

    def react(self, robot_motion: FloatArray, rng: np.random.Generator) -> FloatArray:
        """The person's motion, ``(T', D)``, in the window after the robot's ``(T, D)`` motion."""
        ...


@runtime_checkable
class Robot(Protocol):
    """Something that performs a trajectory of target positions."""

    def execute(self, trajectory: FloatArray) -> FloatArray:
        """Perform ``trajectory`` ``(T, D)``; return the executed positions ``(T', D)``."""
        ...


@dataclass(frozen=True)
class SmoothingRobot:
    """The paper's robot: follows target positions and smooths them (§3.1).

    Outlying targets are removed by a running median over ``median_frames``
    frames, then the path is smoothed by a Gaussian of ``smoothing_s`` seconds;
    an optional speed limit clips fast moves. The hand ends where the smoothed
    targets end.

    Parameters
    ----------
    rate : float, default 25.0
        Frames per second of the trajectory.
    smoothing_s : float, default 0.08
        Standard deviation of the Gaussian smoothing, in seconds (0: none).
    median_frames : int, default 5
        Window of the outlier-removing median filter (1: none).
    max_speed : float or None, default None
        Speed limit in data units per second (e.g. mm/s).
    """

    rate: float = 25.0
    smoothing_s: float = 0.08
    median_frames: int = 5
    max_speed: float | None = None

    def __post_init__(self) -> None:
        if self.rate <= 0 or self.smoothing_s < 0 or self.median_frames < 1:
            raise InvalidInputError(
                f"SmoothingRobot needs rate > 0, smoothing_s >= 0 and median_frames >= 1; got "
                f"rate={self.rate!r}, smoothing_s={self.smoothing_s!r}, "
                f"median_frames={self.median_frames!r}."
            )
        if self.max_speed is not None and self.max_speed <= 0:
            raise InvalidInputError(f"max_speed must be > 0 or None, got {self.max_speed!r}.")

    def execute(self, trajectory: FloatArray) -> FloatArray:
        X = _check_motion(trajectory, "trajectory")
        if self.median_frames > 1 and len(X) >= self.median_frames:
            X = ndimage.median_filter(X, size=(self.median_frames, 1), mode="nearest")
        sigma = self.smoothing_s * self.rate
        if sigma > 0:
            X = ndimage.gaussian_filter1d(X, sigma, axis=0, mode="nearest")
        if self.max_speed is not None:
            step = self.max_speed / self.rate
            out = X.copy()
            for t in range(1, len(X)):
                d = X[t] - out[t - 1]
                norm = np.linalg.norm(d)
                out[t] = out[t - 1] + (d if norm <= step else d * (step / norm))
            X = out
        return X


def tracking_error(robot: Robot, command: FloatArray, target: FloatArray) -> float:
    """RMS distance between what ``robot`` goes through for ``command`` and ``target``.

    One execution (``robot.execute(command)``), compared frame by frame with
    ``target``; the measure :func:`practise` keeps the best command by. With
    hardware it is a real execution.

    Parameters
    ----------
    robot : Robot
    command, target : ndarray, shape (T, D)

    Returns
    -------
    float
        ``sqrt(mean over frames and channels of (executed - target)^2)``, in the
        data's units.

    Raises
    ------
    InvalidInputError
        Not finite ``(T, D)`` arrays of the same shape, or an execution with
        another number of frames.
    """
    return _miss(robot, _check_motion(command, "command"), _check_motion(target, "target"))[1]


def _miss(robot: Robot, command: FloatArray, target: FloatArray) -> tuple[FloatArray, float]:
    """``target - executed`` and its RMS, for checked arrays."""
    if command.shape != target.shape:
        raise InvalidInputError(
            f"command and target must have the same shape, got {command.shape} and {target.shape}."
        )
    executed = _check_motion(robot.execute(command), "robot.execute() result")
    if executed.shape != target.shape:
        raise InvalidInputError(
            f"following a target needs a robot that returns one frame per frame commanded; "
            f"robot.execute() returned shape {executed.shape} for a command of shape "
            f"{target.shape}. Perform without practice (practice=0)."
        )
    miss = target - executed
    return miss, float(np.sqrt(np.mean(miss**2)))


def _learning_gain(gain: Any, name: str) -> float:
    """A learning gain of the practice, checked: a number in (0, 2), where the update is stable."""
    if isinstance(gain, bool) or not (isinstance(gain, int | float) and 0.0 < gain < 2.0):
        raise InvalidInputError(
            f"{name} must be a number in (0, 2) (1: the textbook update), got {gain!r}."
        )
    return float(gain)


def practise(robot: Robot, target: FloatArray, n_updates: int, gain: float = 1.0) -> FloatArray:
    """The command whose execution follows ``target``: iterative learning control.

    A robot that smooths what it is sent (the paper's, :class:`SmoothingRobot`)
    flattens quick strokes: a stroke of a few frames comes out smaller, or not
    at all, and the person may no longer see the motion in it. Iterative
    learning control (P-type, Arimoto, Kawamura & Miyazaki 1984) rehearses the
    motion and corrects the command by what the execution missed:

        ``u_0 = target``,  ``u_{k+1} = u_k + gain * (target - execute(u_k))``.

    For a robot that follows smoothed targets (a linear filter whose gain lies
    in ``(0, 1]`` at every frequency) the tracking error shrinks at every
    frequency the robot passes at all. ``n_updates`` updates are made and each
    command is executed once (``n_updates + 1`` rehearsals); the command
    whose execution had the smallest RMS tracking error (:func:`tracking_error`)
    is returned (``u_0``, the target itself, with ``n_updates=0`` or if no
    update helped: a robot whose errors grow under the update, e.g. one that
    lags behind its targets, is never made worse).

    Parameters
    ----------
    robot : Robot
        Rehearsed with ``robot.execute``; it must return one frame per frame
        commanded. For hardware, every rehearsal is a real execution.
    target : ndarray, shape (T, D)
        What the robot should go through (a key motion's trajectory).
    n_updates : int
        Updates of the command, ``>= 0``.
    gain : float, default 1.0
        Learning gain, in ``(0, 2)``.

    Returns
    -------
    ndarray, shape (T, D)
        The command to send.

    Raises
    ------
    InvalidInputError
        ``n_updates`` or ``gain`` out of range, ``target`` not a finite
        ``(T, D)`` array, or an execution with another number of frames.

    Examples
    --------
    >>> import numpy as np
    >>> robot = SmoothingRobot(median_frames=1)
    >>> t = np.linspace(0.0, 1.0, 50)
    >>> rock = np.c_[40.0 * np.sin(2 * np.pi * 3 * t), np.zeros(50)]
    >>> before = tracking_error(robot, rock, rock)
    >>> after = tracking_error(robot, practise(robot, rock, 3), rock)
    >>> round(before, 1), round(after, 1)
    (5.1, 0.4)
    """
    if isinstance(n_updates, bool) or not isinstance(n_updates, int | np.integer) or n_updates < 0:
        raise InvalidInputError(
            f"n_updates must be an integer >= 0 (0: the target as it is), got {n_updates!r}."
        )
    gain = _learning_gain(gain, "gain")
    target = _check_motion(target, "target")
    best, best_error = target, np.inf
    command = target
    for trial in range(n_updates + 1):
        miss, error = _miss(robot, command, target)
        if error < best_error:
            best, best_error = command, error
        if trial < n_updates:
            command = command + gain * miss
    return best


@dataclass(frozen=True)
class Demonstration:
    """One demonstration: what the robot performed and what it saw in return.

    ``confirming`` marks the demonstrations of the confirmation round
    (:func:`role_reversal`, ``n_confirm``).
    """

    action: Letters
    executed: FloatArray
    reaction: FloatArray
    recognized: tuple[Occurrence, ...]
    confirming: bool = False

    @property
    def trial(self) -> Trial:
        return Trial(self.action, _distinct(o.keyword for o in self.recognized))


@dataclass(frozen=True)
class Response:
    """The robot's answer to a key motion it recognised in the person's motion (SPEC R4).

    Attributes
    ----------
    trigger : Occurrence
        The person's key motion, as recognised.
    response : tuple of int
        The keyword that answers it.
    motion : KeyMotion
        The key motion that performs the answer.
    command : ndarray, shape (T, D)
        What to send to the robot: ``motion.trajectory``, or with
        ``role_reversal(..., practice=...)`` the practised command (:func:`practise`).
    """

    trigger: Occurrence
    response: Letters
    motion: KeyMotion
    command: FloatArray = field(repr=False)


@dataclass
class RoleReversalResult:
    """Outcome of :func:`role_reversal`.

    Attributes
    ----------
    demonstrations : list of Demonstration
        Both rounds, the first round's first.
    baseline : list of tuple of Occurrence
        Keywords recognised in idle windows (robot showed nothing), if recorded.
    evidence : dict keyword -> Evidence
        What the first round's demonstrations drew.
    kept, dropped : tuple of keywords
        The filter's decision (SPEC R3 by default); with a confirmation round,
        the keywords kept in both rounds.
    responses : dict action -> response keyword
        For kept actions that drew a recognised reaction (SPEC R4; with an idle
        baseline, the reaction most over-represented against it), counted over
        both rounds.
    rule : FilterRule
    screened : tuple of keywords
        The keywords the first round kept (``kept`` without a confirmation round).
    confirmation_evidence : dict keyword -> Evidence
        What the screened keywords' confirmation demonstrations drew (empty
        without a confirmation round).
    confirmation_baseline : list of tuple of Occurrence
        The confirmation round's own idle windows.
    practice : int
        Updates of each command in rehearsal (:func:`practise`; 0: none).
    commands : dict keyword -> ndarray, shape (T, D)
        With ``practice``: the command sent for each demonstrated keyword and
        each key motion that performs a response (:func:`practise`); empty
        without practice.
    practice_gain : float
        The practice's learning gain (:func:`role_reversal`'s ``practice_gain``).
    """

    demonstrations: list[Demonstration]
    baseline: list[tuple[Occurrence, ...]]
    evidence: dict[Letters, Evidence]
    kept: tuple[Letters, ...]
    dropped: tuple[Letters, ...]
    responses: dict[Letters, Letters]
    rule: FilterRule
    learner: KeyMotionLearner = field(repr=False)
    screened: tuple[Letters, ...] = ()
    confirmation_evidence: dict[Letters, Evidence] = field(default_factory=dict)
    confirmation_baseline: list[tuple[Occurrence, ...]] = field(default_factory=list)
    practice: int = 0
    commands: dict[Letters, FloatArray] = field(default_factory=dict, repr=False)
    practice_gain: float = 1.0

    def command(self, keyword: Sequence[int]) -> FloatArray:
        """What the robot is sent to perform ``keyword``: its practised command, or its motion."""
        kw = tuple(int(k) for k in keyword)
        if kw in self.commands:
            return self.commands[kw]
        return self.learner.motion(kw).trajectory

    def respond(self, observed_motion: FloatArray) -> list[Response]:
        """Answer the person's motion as the person answered the robot (role reversal).

        Recognises keywords in ``observed_motion`` (SPEC R1); for every recognised
        kept keyword with a learned response, returns the response keyword and
        its motion, in time order.
        """
        out = []
        for occ in self.learner.recognize(observed_motion):
            if occ.keyword in self.responses:
                r = self.responses[occ.keyword]
                performs = _key_motion(self.learner, r)
                out.append(Response(occ, r, self.learner.motion(performs), self.command(performs)))
        return out


def recognize_reaction(learner: KeyMotionLearner, reaction: FloatArray) -> tuple[Occurrence, ...]:
    """SPEC R1: keywords in the person's reaction, with the frozen model and word list.

    With ``merge_shapes``, a key motion merged into another by its shape is
    read on its own too (:meth:`KeyMotionLearner.recognize`, ``members``), so
    an answer counts both as its shape and as the movements that spell it.
    """
    X = _check_motion(reaction, "reaction")
    if getattr(learner, "merge_shapes", False):
        return tuple(learner.recognize(X, members=True))
    return tuple(learner.recognize(X))


def _key_motion(learner: KeyMotionLearner, answer: Letters) -> Letters:
    """The key motion that performs ``answer``: itself, or the one it was merged into."""
    if not getattr(learner, "merge_shapes", False):
        return answer
    return learner._key_motion_of(answer)


def role_reversal(
    learner: KeyMotionLearner,
    tutor: Tutor,
    robot: Robot | None = None,
    *,
    n_demos: int = 5,
    rule: FilterRule | None = None,
    keywords: Sequence[Sequence[int]] | None = None,
    n_baseline: int = 0,
    n_confirm: int = 0,
    practice: int = 0,
    practice_gain: float = 1.0,
    random_state: int | np.random.Generator | None = None,
) -> RoleReversalResult:
    """Run the paper's phase 3: demonstrate each keyword, observe, filter, learn responses.

    Parameters
    ----------
    learner : fitted KeyMotionLearner
    tutor : Tutor
        Reacts to what the robot performs.
    robot : Robot, default SmoothingRobot()
    n_demos : int, default 5
        Demonstrations per keyword (paper: 5).
    rule : FilterRule, default MajorityRule()
        SPEC R3; see :mod:`keymotion.reactions` for alternatives.
    keywords : keywords to demonstrate (default: all of ``learner.keywords_``).
    n_baseline : int, default 0
        Idle windows to record first (needs ``tutor.idle(rng)``).
    n_confirm : int, default 0
        Demonstrations per keyword in a confirmation round. The keywords the
        first round keeps are demonstrated again ``n_confirm`` times, with
        ``n_baseline`` new idle windows, and the rule judges them again on
        these new trials alone; a keyword stays kept only if both rounds keep
        it (a replication). Every keyword is one test of the rule, so with
        ten meaningless keywords tested at level 0.05 a single round keeps
        one of them about every other run; a meaningless keyword passes two
        independent rounds with chance about 0.05². 0 (the paper): one round.
    practice : int, default 0
        Before its first demonstration the robot rehearses each keyword's
        motion ``practice + 1`` times and corrects its command by what the
        execution missed (:func:`practise`, iterative learning control); the
        person then sees the practised command executed, and responses are
        performed the same way. 0 (the paper): the trajectory is sent as it
        is. The rehearsals are executions the person does not react to.
    practice_gain : float in (0, 2), default 1.0
        The learning gain of the practice (:func:`practise`'s ``gain``). 1 is
        the textbook P-type update. A stroke the robot passes at a small
        fraction of its size converges faster with a larger gain: with the
        paper's robot the tables are level at 1.5; a stiffer robot (a 7-frame
        median, 0.12 s) gets 151 of 160 key motions judged right after 2
        updates against 145 at 1 (docs/demo.md, "Tried on 2026-12-25 (fourth
        session), not kept"; ``benchmarks/bench_practice.py --gain``), and the
        averaged exemplar's quick strokes are practised to the person's size
        in fewer rehearsals. ``keymotion demo`` uses 1.5 (since 2026-12-25,
        with the averaged exemplar; docs/demo.md, "The exemplar averaged").
    random_state : seed or Generator, passed to the tutor.
        The confirmation round draws from a stream spawned from it
        (``Generator.spawn``), so its idle windows are the same whichever and
        however many keywords the first round demonstrated.

    Returns
    -------
    RoleReversalResult
    """
    learner._check_fitted()
    if not isinstance(tutor, Tutor):
        raise InvalidTypeError(
            f"tutor must have a react(robot_motion, rng) method, got {type(tutor).__name__}."
        )
    robot = SmoothingRobot() if robot is None else robot
    if not isinstance(robot, Robot):
        raise InvalidTypeError(
            f"robot must have an execute(trajectory) method, got {type(robot).__name__}."
        )
    if isinstance(n_demos, bool) or not isinstance(n_demos, int) or n_demos < 1:
        raise InvalidInputError(f"n_demos must be an integer >= 1, got {n_demos!r}.")
    if isinstance(n_confirm, bool) or not isinstance(n_confirm, int) or n_confirm < 0:
        raise InvalidInputError(
            f"n_confirm must be an integer >= 0 (0: no confirmation round), got {n_confirm!r}."
        )
    if isinstance(practice, bool) or not isinstance(practice, int) or practice < 0:
        raise InvalidInputError(
            f"practice must be an integer >= 0 (0: no rehearsal), got {practice!r}."
        )
    practice_gain = _learning_gain(practice_gain, "practice_gain")
    rule = MajorityRule() if rule is None else rule
    rng = np.random.default_rng(random_state)
    # The confirmation round draws from a stream of its own (spawning leaves ``rng`` as it
    # is): its idle windows and reactions do not depend on how many keywords the first
    # round demonstrated, so settings that find other keywords are compared on the same
    # person's idle behaviour.
    try:
        confirm_rng = rng.spawn(1)[0]
    except TypeError:  # a bit generator without a SeedSequence (e.g. a legacy RandomState's)
        confirm_rng = np.random.default_rng(int(rng.integers(2**63)))
    actions = learner.keywords_ if keywords is None else tuple(tuple(k) for k in keywords)
    idle = getattr(tutor, "idle", None)
    if n_baseline and idle is None:
        raise InvalidTypeError(
            f"n_baseline={n_baseline} needs a tutor with an idle(rng) method; "
            f"{type(tutor).__name__} has none."
        )

    def idle_windows(rng: np.random.Generator) -> list[tuple[Occurrence, ...]]:
        if not n_baseline or idle is None:
            return []
        return [recognize_reaction(learner, idle(rng)) for _ in range(n_baseline)]

    commands: dict[Letters, FloatArray] = {}

    def command(action: Letters) -> FloatArray:
        if action not in commands:
            commands[action] = practise(
                robot, learner.motion(action).trajectory, practice, gain=practice_gain
            )
        return commands[action]

    def demonstrate(
        action: Letters, n: int, confirming: bool, rng: np.random.Generator
    ) -> list[Demonstration]:
        sent = command(action) if practice else learner.motion(action).trajectory
        out = []
        for _ in range(n):
            executed = _check_motion(robot.execute(sent), "robot.execute() result")
            reaction = _check_motion(tutor.react(executed, rng), "tutor.react() result")
            recognized = recognize_reaction(learner, reaction)
            out.append(Demonstration(action, executed, reaction, recognized, confirming))
        return out

    # The contingency rule counts a response wherever a recognised keyword performs it.
    answers = learner.keywords_ if isinstance(rule, ContingencyRule) and rule.inside else None

    def judged(
        demos: list[Demonstration], windows: list[tuple[Occurrence, ...]]
    ) -> tuple[dict[Letters, Evidence], tuple[Letters, ...]]:
        evidence = collect_evidence((d.trial for d in demos), answers)
        kept, _ = select_keywords(evidence, rule, _baseline(windows, answers))
        return evidence, kept

    baseline = idle_windows(rng)
    demos = [d for action in actions for d in demonstrate(action, n_demos, False, rng)]
    evidence, kept = judged(demos, baseline)
    screened = kept
    confirmation_baseline: list[tuple[Occurrence, ...]] = []
    confirmation_evidence: dict[Letters, Evidence] = {}
    if n_confirm and screened:
        confirmation_baseline = idle_windows(confirm_rng)
        again = [
            d for action in screened for d in demonstrate(action, n_confirm, True, confirm_rng)
        ]
        confirmation_evidence, kept = judged(again, confirmation_baseline)
        demos += again
    dropped = tuple(a for a in evidence if a not in kept)
    both = collect_evidence(d.trial for d in demos)
    responses = response_table(both, kept, _baseline(baseline + confirmation_baseline))
    if practice:  # the answers are performed as the demonstrations were
        for answer in responses.values():
            command(_key_motion(learner, answer))
    return RoleReversalResult(
        demonstrations=demos,
        baseline=baseline,
        evidence=evidence,
        kept=kept,
        dropped=dropped,
        responses=responses,
        rule=rule,
        learner=learner,
        screened=screened,
        confirmation_evidence=confirmation_evidence,
        confirmation_baseline=confirmation_baseline,
        practice=practice,
        commands=commands,
        practice_gain=practice_gain,
    )


def _baseline(
    windows: Sequence[tuple[Occurrence, ...]], keywords: Sequence[Letters] | None = None
) -> Baseline | None:
    """The counts of idle windows (with ``keywords``, of what they perform), None without any."""
    if not windows:
        return None
    return Baseline.from_windows(([o.keyword for o in w] for w in windows), keywords)


def _distinct(items) -> tuple[Letters, ...]:
    return tuple(dict.fromkeys(items))


def _check_motion(X, name: str) -> FloatArray:
    arr = np.asarray(X, dtype=np.float64)
    if arr.ndim != 2 or len(arr) < 2:
        raise InvalidInputError(
            f"{name} must be a (T, D) array with T >= 2, got shape {arr.shape}."
        )
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} contains NaN or inf; interpolate missing samples.")
    return arr
