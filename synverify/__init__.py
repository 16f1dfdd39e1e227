"""synverify: check synergistic hybrid feedback designs (Wang & Tayebi, IEEE TAC 2024).

Give it a candidate quadruple (V, κ, ϖ, Θ) — or a parameter set of the paper's navigation
instance — and it certifies or falsifies each condition of Definition 1 and Assumption 1,
says how each verdict was reached, and simulates the hybrid closed loop to confirm.
"""

__version__ = "0.1.0"
