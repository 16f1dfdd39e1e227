"""Shared reference problems: the paper preset, its design and its quick certificate."""

import pytest

from synverify.navigation.certify import certify_design
from synverify.navigation.design import build_design
from synverify.navigation.params import preset
from synverify.search.budget import budget


@pytest.fixture(scope="session", autouse=True)
def session_cache_dir(tmp_path_factory):
    """The persistent cache (synverify.cache) in a directory of this session: tests neither
    read a user's cache nor write to it (subprocesses inherit the variable)."""
    import os

    from synverify.cache import DIR_ENV

    saved = os.environ.get(DIR_ENV)
    os.environ[DIR_ENV] = str(tmp_path_factory.mktemp("synverify-cache"))
    yield os.environ[DIR_ENV]
    if saved is None:
        del os.environ[DIR_ENV]
    else:
        os.environ[DIR_ENV] = saved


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

    return dataclasses.replace(quick, name="quick-search-only", proof_boxes=0)
