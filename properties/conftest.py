"""The modules of this folder other than ``test_generic`` state claims of the paper's navigation
instance (§IV): on any other design under test they are skipped, with the reason."""

import pytest

GENERIC = "test_generic"
"""The module that runs the package's suite for any design (never skipped here)."""


@pytest.fixture(autouse=True)
def _navigation_only(request):
    if request.module.__name__.rpartition(".")[2] != GENERIC:
        request.getfixturevalue("synverify_params")  # skips on a design other than navigation
