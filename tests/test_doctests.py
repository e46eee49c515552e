"""The examples in the docstrings of the course's packages run as written (one doctest run).

Every module of rotations/, autograder/ and lectures/ whose source shows an example (``>>>``)
is imported and its examples run with NORMALIZE_WHITESPACE; the reference package's modules
must have examples that run (not only skipped ones)."""

from __future__ import annotations

import doctest
import importlib

import pytest

from tests.support import ROOT

PACKAGES = ("rotations", "autograder", "lectures")


def modules_with_examples() -> list[str]:
    names = []
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            if path.name == "__main__.py" or ">>>" not in path.read_text(encoding="utf-8"):
                continue
            parts = path.relative_to(ROOT).with_suffix("").parts
            names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def test_the_search_finds_the_reference_modules():
    found = set(modules_with_examples())
    assert {"rotations.quaternion", "rotations.euler", "rotations.exponential"} <= found


@pytest.mark.parametrize("name", modules_with_examples())
def test_docstring_examples(name):
    # importlib, not attribute access: rotations.rodrigues is also a re-exported function
    module = importlib.import_module(name)
    result = doctest.testmod(
        module, optionflags=doctest.NORMALIZE_WHITESPACE, verbose=False, report=False
    )
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"
    if name.startswith("rotations."):
        assert result.attempted > 0, f"{name}: no example ran"
