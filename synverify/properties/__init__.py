"""The property suite for ANY synergistic design (Wang & Tayebi, IEEE TAC 2024), shipped with the package.

Hypothesis properties of the claims that hold for every synergistic hybrid feedback design, on
the design under test of the pytest plugin (:mod:`synverify.pytest_plugin`)::

    pytest --pyargs synverify.properties --synverify-config my_design.toml
    pytest --pyargs synverify.properties --synverify-preset circle
    pytest --pyargs synverify.properties --hypothesis-profile thorough   # deeper, random

It runs from any directory once synverify is installed (the plugin comes with the package's
``pytest11`` entry point; no conftest is needed). Each property runs on every quadruple the
design has (hybrid, and smooth/backstepping when its design file adds them) and is skipped,
with the reason, where it does not apply. Its docstring names the condition of the paper it
states; a failing property prints the shrunk counterexample in the design's own coordinates.

Modules (:data:`MODULES`):

- ``test_definition`` — Definition 1: C1 (V grows along rays beyond the level of the search
  box), C2 (V = 0 on 𝒜, V > 0 off it), C3 (V̇ ≤ 0 within a rounding tolerance derived from the
  size of the terms), C4 (μ_{V,Θ} > δ at every undesired equilibrium found from hypothesis
  starts), and Assumption 1 for the constructions of Prop. 1/2 at their base's undesired
  critical points;
- ``test_jumps`` — a jump from the jump set lowers V by at least δ (`eqn:V^+`), keeps x, picks
  θ⁺ ∈ Θ and leaves μ = 0 (`eqn:def_G_theta`);
- ``test_closed_loop`` — short simulations of the hybrid closed loop: V does not increase
  during flows (`eqn:dot_V`), at most V(z₀)/δ jumps, and V drops by δ at each jump.

The navigation-specific claims (Lemma 2's gradients by hand, 𝒯, Lemmas 3/4, clearance,
parameter-file fuzzing) live in the repository's ``properties/`` folder, which runs this suite
too.
"""

MODULES = ("test_definition", "test_jumps", "test_closed_loop")
"""The test modules of the suite, in the order they run."""
