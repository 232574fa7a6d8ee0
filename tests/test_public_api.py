"""The curated public API is importable and honest."""

import os
import subprocess
import sys

import keymotion


def test_all_names_exist_and_are_documented():
    for name in keymotion.__all__:
        obj = getattr(keymotion, name)
        assert obj.__doc__, f"{name} has no docstring"
    assert len(set(keymotion.__all__)) == len(keymotion.__all__)


def test_core_does_not_import_cli_or_plotting():
    # nor an extra: scikit-learn is the baselines' (a plain install has none of them)
    code = (
        "import sys, keymotion, keymotion.pipeline, keymotion.experiment; "
        "print(sorted(m for m in ('matplotlib', 'typer', 'rich', 'keymotion.cli', 'sklearn', "
        "'hmmlearn', 'ruptures', 'stumpy') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_one_missing_dependency_error_for_every_extra():
    from keymotion import baselines, errors, plotting

    assert plotting.MissingDependencyError is baselines.MissingDependencyError
    assert plotting.MissingDependencyError is errors.MissingDependencyError
    assert issubclass(errors.MissingDependencyError, errors.KeymotionError)


def test_openmp_workers_wait_passively_unless_the_user_says_otherwise():
    # Spinning OpenMP workers stall numba's parallel E-step when other processes hold
    # the cores (benchmarks/README.md, "Threads"); a value the user set is kept.
    code = "import os, keymotion; print(os.environ['OMP_WAIT_POLICY'])"
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.stdout.strip() == "PASSIVE"
    env["OMP_WAIT_POLICY"] = "ACTIVE"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.stdout.strip() == "ACTIVE"
