"""The suite runs under the plugin's reproducible hypothesis profile (derandomized, no example
database) unless a profile is chosen: loaded here, before its modules are imported."""

from synverify.pytest_plugin import load_ci_profile


def pytest_configure(config):
    load_ci_profile(config)
