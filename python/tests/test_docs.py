"""The examples in the package's docstrings run as written."""

import doctest

import pytest

import swarm_rmp
import swarm_rmp.errors


@pytest.mark.parametrize("module", [swarm_rmp, swarm_rmp.errors], ids=lambda m: m.__name__)
def test_docstring_examples(module):
    failed, attempted = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert attempted > 0 and failed == 0
