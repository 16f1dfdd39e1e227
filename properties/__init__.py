"""Property-based tests of the paper's claims (Wang & Tayebi, IEEE TAC 2024) on one design.

``pytest properties`` runs them on the ``paper`` preset; ``--synverify-config FILE.toml`` on
any parameter file (see :mod:`synverify.pytest_plugin`).
"""
