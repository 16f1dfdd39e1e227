"""Shared reference problems: the paper preset, its design and its quick certificate."""

import pytest

from synverify.navigation.certify import certify_design
from synverify.navigation.model import build_design
from synverify.navigation.params import preset
from synverify.search.budget import budget


@pytest.fixture(scope="session")
def paper():
    return preset("paper")


@pytest.fixture(scope="session")
def paper_design(paper):
    return build_design(paper)


@pytest.fixture(scope="session")
def paper_certificate(paper_design):
    return certify_design(paper_design, ("hybrid", "smooth", "backstepping"), budget("quick"), seed=0)


@pytest.fixture(scope="session")
def quick():
    return budget("quick")


@pytest.fixture(scope="session")
def search_only(quick):
    """The quick budget without the interval engine: the sampling searches on their own."""
    import dataclasses

    return dataclasses.replace(quick, name="quick-search-only", proof_boxes=0, proof_seconds=0.0)
