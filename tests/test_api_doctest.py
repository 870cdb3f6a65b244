"""The Python API's example (module docstring of `meia.api`, shown in the README) runs as written."""

import doctest

import pytest

import meia.api


@pytest.mark.slow
def test_api_example_runs():
    result = doctest.testmod(meia.api, optionflags=doctest.NORMALIZE_WHITESPACE, report=True)
    assert result.attempted >= 8 and result.failed == 0, result
