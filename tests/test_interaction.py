"""The interaction loop with a scripted tutor, and the simulated robot."""

from __future__ import annotations

import numpy as np
import pytest

from keymotion import KeyMotionLearner
from keymotion.datasets import make_motif_sessions
from keymotion.errors import InvalidInputError, InvalidTypeError
from keymotion.interaction import SmoothingRobot, practise, role_reversal, tracking_error
from keymotion.reactions import BetaBernoulliRule, ContingencyRule


class ScriptedTutor:
    """Returns the scripted reactions in order and records what it was shown."""

    def __init__(self, reactions):
        self.reactions = list(reactions)
        self.seen = []

    def react(self, robot_motion, rng):
        self.seen.append(robot_motion)
        return self.reactions.pop(0)


@pytest.fixture(scope="module")
def setup():
    data = make_motif_sessions(random_state=0)
    learner = KeyMotionLearner(n_states=10, n_iter=5, random_state=0).fit(data.sessions)
    assert len(learner.keywords_) >= 2
    first = learner.keywords_[0]
    session = learner.occurrences_[first][0].session
    positive = data.sessions[session]  # contains `first` (and maybe other keywords)
    rest = np.full((125, 3), data.sessions[0][0]) + 0.01 * np.arange(125)[:, None]
    assert learner.recognize(rest) == []
    recognised = tuple(dict.fromkeys(o.keyword for o in learner.recognize(positive)))
    assert first in recognised
    return learner, positive, rest, recognised


def test_loop_keeps_what_draws_reactions_and_learns_responses(setup):
    learner, positive, rest, recognised = setup
    n = len(learner.keywords_)
    script = [positive, positive, rest, positive, rest] + [rest] * 5 * (n - 1)
    tutor = ScriptedTutor(script)
    result = role_reversal(learner, tutor, n_demos=5, random_state=0)
    first = learner.keywords_[0]
    assert result.kept == (first,)
    assert set(result.dropped) == set(learner.keywords_[1:])
    ev = result.evidence[first]
    assert (ev.n_trials, ev.n_positive) == (5, 3)
    assert ev.responses == {r: 3 for r in recognised}
    assert result.responses == {first: min(recognised)}
    assert len(tutor.seen) == 5 * n and not tutor.reactions
    # The robot performed the keyword's motion (smoothed), from its start point.
    np.testing.assert_allclose(tutor.seen[0][0], learner.motion(first).trajectory[0], atol=50)
    # Role reversal: shown a motion that contains `first`, the robot answers.
    answers = result.respond(positive)
    assert any(a.trigger.keyword == first for a in answers)
    assert all(a.response == result.responses[a.trigger.keyword] for a in answers)
    assert all(a.motion is learner.motion(a.response) for a in answers)
    # The Bayesian rule asks for more than 3 of 5.
    tutor = ScriptedTutor(script)
    strict = role_reversal(learner, tutor, rule=BetaBernoulliRule(credibility=0.8))
    assert strict.kept == ()


def test_baseline_windows_need_an_idle_method(setup):
    learner, positive, rest, _ = setup

    class Idle(ScriptedTutor):
        def idle(self, rng):
            return rest

    n = len(learner.keywords_)
    result = role_reversal(learner, Idle([rest] * n), n_demos=1, n_baseline=3)
    assert result.baseline == [(), (), ()]
    with pytest.raises(InvalidTypeError, match="idle"):
        role_reversal(learner, ScriptedTutor([rest] * n), n_demos=1, n_baseline=1)


def test_confirmation_round_keeps_what_is_kept_again(setup):
    learner, positive, rest, recognised = setup
    first, second = learner.keywords_[:2]
    n = len(learner.keywords_)
    # Round 1 (5 each, keyword order): the first two draw 3 of 5 reactions, the rest none.
    # Round 2 (3 each, screened order): the first draws 2 of 3 again, the second none.
    script = [positive, positive, rest, positive, rest] * 2 + [rest] * 5 * (n - 2)
    script += [positive, rest, positive] + [rest] * 3
    tutor = ScriptedTutor(script)
    result = role_reversal(learner, tutor, n_demos=5, n_confirm=3, random_state=0)
    assert not tutor.reactions and len(tutor.seen) == 5 * n + 6
    assert result.screened == (first, second)
    assert result.kept == (first,)
    assert result.dropped == tuple(k for k in learner.keywords_ if k != first)
    assert {a: (e.n_trials, e.n_positive) for a, e in result.confirmation_evidence.items()} == {
        first: (3, 2),
        second: (3, 0),
    }
    assert (result.evidence[second].n_trials, result.evidence[second].n_positive) == (5, 3)
    confirming = [d for d in result.demonstrations if d.confirming]
    assert [d.action for d in confirming] == [first] * 3 + [second] * 3
    assert result.responses == {first: min(recognised)}
    # Without the second round both would be kept, with the same reactions.
    single = role_reversal(learner, ScriptedTutor(script), n_demos=5, random_state=0)
    assert single.kept == single.screened == (first, second)
    assert single.confirmation_evidence == {} and not any(
        d.confirming for d in single.demonstrations
    )


def test_confirmation_round_draws_from_its_own_stream(setup):
    """Its idle windows and reactions do not depend on how many keywords round one showed."""
    learner, positive, rest, _ = setup
    first, second = learner.keywords_[:2]

    class Drawing(ScriptedTutor):
        """Scripted reactions; records a number drawn from the generator at every call."""

        def __init__(self, reactions):
            super().__init__(reactions)
            self.draws = []

        def react(self, robot_motion, rng):
            self.draws.append(("react", rng.random()))
            return super().react(robot_motion, rng)

        def idle(self, rng):
            self.draws.append(("idle", rng.random()))
            return rest

    def run(keywords):
        # `first` answered every time in both rounds; any other keyword never.
        script = [positive] * 5 + [rest] * 5 * (len(keywords) - 1) + [positive] * 5
        tutor = Drawing(script)
        result = role_reversal(
            learner,
            tutor,
            n_demos=5,
            rule=ContingencyRule(),
            keywords=keywords,
            n_baseline=2,
            n_confirm=5,
            random_state=3,
        )
        assert result.kept == result.screened == (first,) and not tutor.reactions
        return tutor.draws

    alone, with_second = run([first]), run([first, second])
    # Round one: two idle windows, then 5 (or 10) reactions, from the seed's stream.
    assert alone[:7] == with_second[:7]
    assert len(with_second) == len(alone) + 5
    # Round two: two idle windows and five reactions, the same whatever round one showed.
    assert alone[7:] == with_second[12:]
    assert [kind for kind, _ in alone[7:]] == ["idle"] * 2 + ["react"] * 5
    # ... and not a continuation of round one's stream.
    continued = np.random.default_rng(3).random(17)
    assert [v for _, v in with_second[:12]] == list(continued[:12])
    assert [v for _, v in with_second[12:]] != list(continued[12:])
    # A generator that cannot spawn (a legacy RandomState's) still gets a stream of its own.
    legacy = np.random.Generator(np.random.RandomState(3)._bit_generator)
    tutor = Drawing([positive] * 5 + [positive] * 5)
    result = role_reversal(
        learner,
        tutor,
        n_demos=5,
        rule=ContingencyRule(),
        keywords=[first],
        n_baseline=2,
        n_confirm=5,
        random_state=legacy,
    )
    assert result.kept == (first,) and len(tutor.draws) == 14


def test_confirmation_round_records_its_own_idle_windows(setup):
    learner, positive, rest, _ = setup
    first = learner.keywords_[0]
    n = len(learner.keywords_)

    class Idle(ScriptedTutor):
        idle_calls = 0

        def idle(self, rng):
            self.idle_calls += 1
            return rest

    # 5 of 5 against 0 of 2 idle windows: one-sided Fisher p = 1/21 < 0.05.
    tutor = Idle([positive] * 5 + [rest] * 5 * (n - 1) + [positive] * 5)
    result = role_reversal(
        learner, tutor, n_demos=5, rule=ContingencyRule(), n_baseline=2, n_confirm=5
    )
    assert result.kept == result.screened == (first,)
    assert tutor.idle_calls == 4 and result.confirmation_baseline == [(), ()]
    # Nothing screened: no confirmation round, no more idle windows.
    tutor = Idle([rest] * 5 * n)
    result = role_reversal(
        learner, tutor, n_demos=5, rule=ContingencyRule(), n_baseline=2, n_confirm=5
    )
    assert result.kept == () and tutor.idle_calls == 2
    assert result.confirmation_baseline == [] and result.confirmation_evidence == {}


def test_loop_rejects_bad_parts(setup):
    learner, _, rest, _ = setup
    with pytest.raises(InvalidTypeError, match="react"):
        role_reversal(learner, object())
    with pytest.raises(InvalidInputError, match="n_demos"):
        role_reversal(learner, ScriptedTutor([]), n_demos=0)
    for bad_confirm in (-1, True, 1.5):
        with pytest.raises(InvalidInputError, match="n_confirm must be an integer >= 0"):
            role_reversal(learner, ScriptedTutor([]), n_confirm=bad_confirm)
    bad = ScriptedTutor([np.full((10, 3), np.nan)] * 100)
    with pytest.raises(InvalidInputError, match=r"tutor.react\(\) result contains NaN"):
        role_reversal(learner, bad)


def test_smoothing_robot_removes_outliers_and_keeps_length():
    t = np.linspace(0, 1, 50)
    path = np.column_stack([100 * t, np.zeros(50), np.full(50, 5.0)])
    spiky = path.copy()
    spiky[20, 1] = 500.0
    out = SmoothingRobot().execute(spiky)
    assert out.shape == path.shape
    assert np.abs(out[:, 1]).max() < 1.0
    np.testing.assert_allclose(out[9:-9, 0], path[9:-9, 0], atol=1e-9)  # a ramp stays a ramp
    slow = SmoothingRobot(max_speed=25.0 * 1.0).execute(path)  # 1 mm per frame at most
    assert np.linalg.norm(np.diff(slow, axis=0), axis=1).max() <= 1.0 + 1e-9
    with pytest.raises(InvalidInputError, match="rate"):
        SmoothingRobot(rate=0)


def _tracking_error(robot, command, target):
    return float(np.sqrt(np.mean((robot.execute(command) - target) ** 2)))


def test_tracking_error_is_the_rms_miss_of_one_execution():
    robot = SmoothingRobot()
    rng = np.random.default_rng(1)
    target = rng.normal(size=(30, 3)).cumsum(axis=0)
    command = target + rng.normal(size=(30, 3))
    assert tracking_error(robot, command, target) == pytest.approx(
        _tracking_error(robot, command, target)
    )
    with pytest.raises(InvalidInputError, match=r"same shape, got \(29, 3\) and \(30, 3\)"):
        tracking_error(robot, command[:-1], target)


def test_practice_is_iterative_learning_control_of_the_robots_tracking():
    """Against the update written out by hand, on a robot that flattens quick strokes."""
    robot = SmoothingRobot()
    rng = np.random.default_rng(0)
    t = np.arange(40) / 25.0
    # strokes of 0.2 s, 80 mm from side to side, with 1 mm of sensor noise
    rock = np.c_[40 * np.sin(2 * np.pi * 2.5 * t), np.zeros(40), rng.normal(size=40)]
    u = rock.copy()
    commands, errors = [], []
    for _ in range(4):
        commands.append(u)
        errors.append(_tracking_error(robot, u, rock))
        u = u + (rock - robot.execute(u))
    commands.append(u)
    errors.append(_tracking_error(robot, u, rock))
    for n in range(5):
        practised = practise(robot, rock, n)
        best = int(np.argmin(errors[: n + 1]))
        np.testing.assert_array_equal(practised, commands[best])
    assert np.all(np.diff(errors) < 0)
    # The robot flattens the strokes to a third of their size; practised twice, two thirds.
    sizes = [np.ptp(robot.execute(u)[5:-5, 0]) for u in (rock, practise(robot, rock, 2))]
    assert sizes[0] < 30 < 50 < sizes[1]

    # A robot that goes through its targets needs no practice: the target comes back.
    class Exact:
        def execute(self, trajectory):
            return np.array(trajectory)

    np.testing.assert_array_equal(practise(Exact(), rock, 3), rock)


def test_practice_never_makes_a_lagging_robot_worse():
    """P-type learning control diverges on a robot that lags; the target is kept then."""

    class Lagging:
        def execute(self, trajectory):
            X = np.asarray(trajectory)
            return np.vstack([X[:1].repeat(3, axis=0), X[:-3]])

    robot = Lagging()
    t = np.arange(60) / 25.0
    wave = np.c_[40 * np.sin(2 * np.pi * 2 * t), 40 * np.cos(2 * np.pi * 2 * t)]
    out = practise(robot, wave, 6)
    assert _tracking_error(robot, out, wave) <= _tracking_error(robot, wave, wave)


def test_practice_rejects_bad_input():
    wave = np.c_[np.sin(np.arange(20.0)), np.cos(np.arange(20.0))]
    for bad in (-1, 1.5, True, "2"):
        with pytest.raises(InvalidInputError, match=r"n_updates must be an integer >= 0 .*, got"):
            practise(SmoothingRobot(), wave, bad)
    for bad in (0.0, 2.0, "1", True):
        with pytest.raises(InvalidInputError, match=r"gain must be a number in \(0, 2\)"):
            practise(SmoothingRobot(), wave, 1, gain=bad)
    with pytest.raises(InvalidInputError, match="target contains NaN"):
        practise(SmoothingRobot(), np.full((5, 2), np.nan), 1)

    class Shorter:
        def execute(self, trajectory):
            return np.asarray(trajectory)[:-1]

    with pytest.raises(InvalidInputError, match=r"one frame per frame commanded.*\(19, 2\)"):
        practise(Shorter(), wave, 1)


def test_loop_performs_the_practised_command(setup):
    learner, positive, rest, _ = setup
    n = len(learner.keywords_)
    first = learner.keywords_[0]
    script = [positive, positive, rest, positive, rest] + [rest] * 5 * (n - 1)
    robot = SmoothingRobot()
    plain = role_reversal(learner, ScriptedTutor(script), robot, random_state=0)
    tutor = ScriptedTutor(script)
    result = role_reversal(learner, tutor, robot, practice=2, random_state=0)
    assert plain.commands == {} and set(result.commands) == set(learner.keywords_)
    for kw in learner.keywords_:
        np.testing.assert_array_equal(
            result.command(kw), practise(robot, learner.motion(kw).trajectory, 2)
        )
        np.testing.assert_array_equal(plain.command(kw), learner.motion(kw).trajectory)
    # What the person saw is the practised command as the robot executes it.
    np.testing.assert_array_equal(tutor.seen[0], robot.execute(result.command(first)))
    assert result.kept == plain.kept == (first,)
    answers = result.respond(positive)
    assert answers and all(
        a.command is result.commands[result.responses[a.trigger.keyword]] for a in answers
    )
    for bad in (-1, True, 0.5):
        with pytest.raises(InvalidInputError, match="practice must be an integer >= 0"):
            role_reversal(learner, ScriptedTutor([]), practice=bad)
    # the learning gain is practise's: another command, the one practise gives with it
    quick = role_reversal(
        learner, ScriptedTutor(script), robot, practice=2, practice_gain=1.5, random_state=0
    )
    assert quick.practice_gain == 1.5 and result.practice_gain == 1.0
    for kw in learner.keywords_:
        np.testing.assert_array_equal(
            quick.command(kw), practise(robot, learner.motion(kw).trajectory, 2, gain=1.5)
        )
    assert any(not np.array_equal(quick.command(k), result.command(k)) for k in learner.keywords_)
    for bad in (0, 2, -0.5, True, "1"):
        with pytest.raises(InvalidInputError, match=r"practice_gain must be a number in \(0, 2\)"):
            role_reversal(learner, ScriptedTutor([]), practice=1, practice_gain=bad)


class SpellingLearner:
    """A fitted-looking learner whose recognition reads frame 0's marker as a keyword.

    Marker 1 is the whole answer ``(1, 0, 2, 0, 2, 0)``, marker 2 its half ``(2, 0)``,
    0 nothing: the same answer read in two spellings, one inside the other.
    """

    whole, half = (1, 0, 2, 0, 2, 0), (2, 0)
    keywords_ = (whole, half)

    def _check_fitted(self):
        pass

    def motion(self, keyword):
        from keymotion.motion import KeyMotion

        return KeyMotion(tuple(keyword), np.array([4]), np.zeros((1, 3)), np.zeros((5, 3)), 1)

    def recognize(self, X):
        from keymotion.occurrences import Occurrence

        read = {1: self.whole, 2: self.half}.get(int(X[0, 0]))
        return [] if read is None else [Occurrence(0, 0, len(X), keyword=read)]


def test_the_contingency_rule_counts_what_the_reactions_perform():
    from keymotion.reactions import collect_evidence

    learner = SpellingLearner()
    marker = {k: np.full((20, 3), float(k)) for k in (0, 1, 2)}

    class Tutor(ScriptedTutor):
        idle_calls = 0

        def idle(self, rng):  # the half once in 10 idle windows, as held-out seed 19
            self.idle_calls += 1
            return marker[2 if self.idle_calls == 1 else 0]

    answers = [marker[m] for m in (2, 1, 2, 1, 2)]  # after the whole: 3 halves, 2 wholes
    kept = {}
    for inside in (True, False):
        tutor = Tutor(answers + [marker[0]] * 5)  # nothing after the half
        rule = ContingencyRule(inside=inside)
        result = role_reversal(learner, tutor, n_demos=5, rule=rule, n_baseline=10)
        trials = [d.trial for d in result.demonstrations]
        assert result.evidence == collect_evidence(trials, learner.keywords_ if inside else None)
        kept[inside] = result.kept
        whole = result.evidence[learner.whole].responses
        assert whole == ({learner.half: 5, learner.whole: 2} if inside else
                         {learner.half: 3, learner.whole: 2})  # fmt: skip
    # 5 of 5 against 1 of 10 idle windows (p 0.002) against 3 of 5 (p 0.08): kept only inside.
    assert kept == {True: (learner.whole,), False: ()}
