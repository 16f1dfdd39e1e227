"""The repository's suites (tests/, properties/) run under the plugin's reproducible hypothesis
profile (derandomized, no example database) unless a profile is chosen."""

from synverify.pytest_plugin import load_ci_profile


def pytest_configure(config):
    load_ci_profile(config)
