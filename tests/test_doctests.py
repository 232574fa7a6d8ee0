"""The examples in the docstrings run and print what they say."""

import doctest
import importlib
import pkgutil

import pytest

import keymotion

MODULES = sorted(m.name for m in pkgutil.iter_modules(keymotion.__path__, "keymotion."))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), report=True)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples in {name} failed"


def test_the_examples_are_found():
    finder = doctest.DocTestFinder()
    found = sum(
        len(test.examples) for n in MODULES for test in finder.find(importlib.import_module(n))
    )
    assert found >= 60, found  # 62 when written
