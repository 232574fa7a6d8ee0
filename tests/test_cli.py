"""The console script, driven through its entry point."""

from keymotion.cli import main


def test_example_runs_and_prints_keywords(capsys):
    assert main(["example", "--quiet", "--seed", "0"]) == 0
    out = capsys.readouterr().out
    assert "keywords" in out and "21 sessions" in out


def test_version_and_user_errors(capsys):
    assert main(["--version"]) == 0
    assert "keymotion" in capsys.readouterr().out
    assert main(["example", "--quiet", "--states", "0"]) == 2
    assert "n_states must be an integer >= 1, got 0" in capsys.readouterr().err
    assert main(["no-such-command"]) == 2


def test_evaluate_is_a_command(tmp_path, capsys):
    from keymotion.cli import main

    code = main(["evaluate", "-d", "tutor", "-m", "keymotion", "-m", "keymotion-mdl",
                 "--seeds", "1", "--quick", "--quiet", "--out", str(tmp_path)])  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0
    assert (
        "keymotion's method (learned Z with a sticky prior, windowed start, 50 EM it., "
        "3 restarts, every state at least 0.5 s long, MDL chunker with phrases)" in out
    )
    assert (tmp_path / "evaluation.md").read_text().strip() in out
    assert main(["evaluate", "-d", "nosuch", "--quick"]) == 2
