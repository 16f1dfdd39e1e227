"""Property-based tests of the paper's claims (Wang & Tayebi, IEEE TAC 2024) on one design.

``pytest properties`` runs them on the ``paper`` preset; ``--synverify-config FILE.toml`` on any
design file, ``--synverify-preset NAME`` on any preset (see :mod:`synverify.pytest_plugin`).
``test_generic`` runs the package's suite for any design (``synverify.properties``); the other
modules are navigation-only (Lemma 2's gradients by hand, 𝒯, Lemmas 3/4, clearance and
convergence, the parameter loader fuzzed) and skip, with the reason, on other designs.
"""
