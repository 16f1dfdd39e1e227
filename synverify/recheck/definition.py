"""C1, C2 and C3 of Definition 1 re-checked. C3 by the dissipation certificate V̇ ≡ wᵀQw: Q ⪯ 0
(and its largest eigenvalue) and the identity (its residual reduced to 0 by sympy) in exact
rationals — a proof; an identity is never only sampled. C2 and C3 by an SOS certificate (a
polynomial design, :mod:`synverify.proof.sos`): the target (V, or −V̇) and the multipliers (the
design's hᵢ, ρ = Π_a‖z − a‖²) rebuilt from the design, every stored Gram matrix shown ⪰ 0 by
the signs of its characteristic polynomial (python-flint, exact; the verification used an
LDLᵀ), the identity target = Σ (bᵀGb)·g expanded by sympy, and for C2 ε > 0 and V = 0 on 𝒜.
C2 by the interval engine: each stored local box around 𝒜, every leaf of the stored paving in
mpmath.iv, the exterior re-run; C1 by the compactified exterior's growth, re-run."""

from __future__ import annotations

import re

import numpy as np

from .common import (BOOK, CONSISTENCY, EXACT, FLOAT, FOUND_AUTOMATICALLY, IV, PROOF, error, exterior, floats, identity_exact, iv,
                     named, paved, quote, rational, show_box, table)


# C3 ------------------------------------------------------------------------------------------

def c3(s, q, name, condition, result, claim):
    """V̇ ≡ wᵀQw with Q ⪯ 0 in exact rationals; Q ≺ 0 (``details['definite']``) when its
    largest eigenvalue is bounded below 0 exactly, which Ψ of a construction rests on."""
    import sympy as sp

    diss = q.dissipation
    if diss is None and str(result.details.get("certificate", "")).startswith(FOUND_AUTOMATICALLY):
        from ..model.quadruple import discover_dissipation
        from ..search.sampling import domain_points

        diss = discover_dissipation(q, domain_points)
        claim.add(CONSISTENCY, FLOAT, diss is not None, "the certificate's Q was found automatically "
                  "(F = M∇V): fitted again on the rebuilt design, then proved below" if diss is not None
                  else "the certificate's Q was found automatically, but no F = M∇V fits the rebuilt design")
    if diss is None:
        claim.add(PROOF, EXACT, False, "the rebuilt design has no dissipation certificate V̇ ≡ wᵀQw")
        return
    if diss.Q.free_symbols & set(q.coordinates):
        claim.add(PROOF, EXACT, False, "Q depends on the state; only a constant Q is accepted")
        return
    S = rational(diss.Q, q.parameters)
    S = (S + S.T) / 2
    if S.free_symbols:
        claim.add(PROOF, EXACT, False, f"Q has symbols without values: {sorted(map(str, S.free_symbols))}")
        return
    semidefinite = psd(-S)
    claim.add(PROOF, EXACT, semidefinite, "Q ⪯ 0: every principal minor of −(Q + Qᵀ)/2 is ≥ 0 "
              "(exact rationals)" if semidefinite else "Q is not negative semidefinite: a principal "
              "minor of −(Q + Qᵀ)/2 is negative (exact rationals)")
    if semidefinite:
        top = float(np.linalg.eigvalsh(np.array(S, dtype=float)).max())
        bound = sp.Rational(repr(top + 1e-12 * (1 + abs(top))))
        certain = psd(bound * sp.eye(S.shape[0]) - S)
        definite = certain and bound < 0
        claim.details["definite"] = bool(definite)
        claim.details["max_eigenvalue_bound"] = float(bound)
        found = re.search(r"eig\(Q\) ≤ (\S+)", result.message)
        said = _float(found.group(1).rstrip(".,;")) if found else None
        agrees = said is None or abs(said - top) <= 5e-3 * abs(top) + 1e-12
        text = (f"largest eigenvalue of Q ≤ {float(bound):.6g} (tI − Q ⪰ 0 exactly)"
                + (", so Q ≺ 0" if definite else ""))
        if said is not None:
            text += f"; the certificate says eig(Q) ≤ {said:g}" + ("" if agrees else ", which disagrees")
        claim.add(PROOF, EXACT, certain and agrees, text)
    identity_exact(q, claim, "V̇ ≡ wᵀQw", [q.V_dot], [(diss.w.T * diss.Q * diss.w)[0, 0]])


def _float(text):
    try:
        return float(text)
    except ValueError:
        return None


def psd(M) -> bool:
    """Exact test that the symmetric rational matrix M is positive semidefinite: every
    principal minor ≥ 0."""
    from itertools import combinations

    n = M.shape[0]
    for size in range(1, n + 1):
        for rows in combinations(range(n), size):
            if M.extract(list(rows), list(rows)).det() < 0:
                return False
    return True


# C1, C2, C3 by an SOS certificate ----------------------------------------------------------

def sos(s, q, name, condition, result, claim):
    """The stored Gram matrices against the rebuilt design: each ⪰ 0 (ε·ρ's ≻ 0) by its
    characteristic polynomial, and target ≡ Σₖ (bₖᵀGₖbₖ)·gₖ expanded exactly (target × ‖z − a‖²
    after a degree raising, with target(a) ≥ 0)."""
    import sympy as sp

    from ..model.identity import as_written
    from ..proof.sos import rho

    key = f"quadruples.{name}.conditions.{condition}.sos.certificate"
    cert = (result.details.get("sos") or {}).get("certificate")
    coordinates = list(q.coordinates)
    if not isinstance(cert, dict) or cert.get("coordinates") != [str(c) for c in coordinates]:
        claim.add(PROOF, BOOK, False, f"{key}: no SOS certificate over the design's coordinates "
                  f"{[str(c) for c in coordinates]} is stored")
        return
    shift = _rationals(cert.get("shift"), len(coordinates), f"{key}.shift")
    z = [c - a for c, a in zip(coordinates, shift)]
    multipliers = {"σ₀": sp.Integer(1), "ε·ρ": rho(coordinates, q.desired)}
    multipliers.update({f"s{i}·h{i}": h for i, h in enumerate(q.domain)})
    total, failed, names = sp.Integer(0), [], []
    squares = cert.get("squares")
    if not isinstance(squares, list) or not all(isinstance(sq, dict) for sq in squares):
        raise error(f"{key}.squares", "must be a list of tables", squares)
    for k, square in enumerate(squares):
        label = f"{key}.squares[{k}]"
        names.append(square.get("name"))
        if square.get("name") not in multipliers:
            failed.append(f"{label}: unknown multiplier {square.get('name')!r}")
            continue
        exponents = square.get("basis_exponents")
        if not isinstance(exponents, list) or not all(
                isinstance(m, list) and len(m) == len(z) and all(isinstance(e, int) and e >= 0 for e in m)
                for m in exponents):
            raise error(f"{label}.basis_exponents", f"must list monomials as {len(z)} exponents each", exponents)
        basis = sp.Matrix([sp.Mul(*[zi ** e for zi, e in zip(z, m)]) for m in exponents])
        G = _upper_to_matrix(square.get("gram_upper"), len(basis), label)
        ok, text = psd_by_charpoly(G, square["name"] == "ε·ρ")
        if not ok:
            failed.append(f"{label} ({square['name']}): {text}")
        total += (basis.T * G * basis)[0, 0] * multipliers[square["name"]]
    positive = condition in ("C1", "C2")  # V ≥ ε·ρ (C1: ρ grows without bound), else −V̇ ≥ 0
    target = rational(sp.Matrix([q.V if positive else -q.V_dot]), q.parameters)[0]
    raised = cert.get("raised", 0)
    if not isinstance(raised, int) or isinstance(raised, bool) or not 0 <= raised <= 4:
        raise error(f"{key}.raised", "must be an integer from 0 to 4", raised)
    if raised:  # ‖z − a‖^(2·raised)·target = Σ …: target ≥ 0 off a, and at a exactly
        at = target.xreplace(dict(zip(coordinates, shift)))
        claim.add(PROOF, EXACT, at >= 0, f"degree raised {raised}×: the target at the shift point is "
                  f"{at} ≥ 0" if at >= 0 else f"degree raised, but the target at the shift point is {at} < 0")
        target = sp.expand(target * sum(zi ** 2 for zi in z) ** raised)
    if positive and "ε·ρ" not in names:
        failed.append("no ε·ρ term: the certificate shows V ≥ 0 only, not V > 0 off 𝒜")
    claim.add(PROOF, "python-flint, exact rationals (characteristic polynomials)", not failed,
              f"{len(names)} Gram matrices ⪰ 0 (signs of det(tI − G) alternate)"
              + (", ε > 0" if positive else "") if not failed else "; ".join(failed))
    residual = sp.expand(target - sp.expand(total))
    what = "V − Σₖ sₖgₖ" if positive else "−V̇ − Σₖ sₖgₖ"
    claim.add(PROOF, EXACT, residual == 0, f"{what} ≡ 0 (sympy, expanded; the multipliers rebuilt "
              "from the design)" if residual == 0 else f"the SOS identity fails: {what} = "
              f"{quote(residual, 120)} ≢ 0")
    if condition == "C2":
        values = [target.xreplace({c: as_written(v) for c, v in zip(coordinates, a)})
                  for a in q.desired]
        claim.add(PROOF, EXACT, all(v == 0 for v in values), "V = 0 exactly on 𝒜" if all(
            v == 0 for v in values) else f"V ≠ 0 on 𝒜: {values}")


def _rationals(entries, size, key):
    """Stored rational strings ('3/4') as sympy Rationals, parsed without evaluating them."""
    import fractions

    import sympy as sp

    if not isinstance(entries, list) or len(entries) != size:
        raise error(key, f"must list {size} rationals such as '3/4'", entries)
    try:
        values = [fractions.Fraction(str(e)) for e in entries]
    except (ValueError, ZeroDivisionError):
        raise error(key, "entries must be rationals such as '3/4'", entries) from None
    return [sp.Rational(v.numerator, v.denominator) for v in values]


def _upper_to_matrix(entries, size, key):
    """A symmetric sympy matrix from the rational strings of its upper triangle, row by row."""
    import sympy as sp

    values = iter(_rationals(entries, size * (size + 1) // 2, f"{key}.gram_upper"))
    G = sp.zeros(size, size)
    for i in range(size):
        for j in range(i, size):
            G[i, j] = G[j, i] = next(values)
    return G


def psd_by_charpoly(G, strict=False):
    """(ok, text): the rational symmetric G is PSD iff the coefficients cₖ of det(tI − G)
    alternate, (−1)ⁿ⁻ᵏcₖ ≥ 0 (its roots are real: Descartes); positive definite iff also
    c₀ ≠ 0. Exact, in python-flint; independent of the LDLᵀ that produced the certificate."""
    import flint

    n = G.shape[0]
    M = flint.fmpq_mat(n, n, [flint.fmpq(int(v.p), int(v.q)) for v in G])
    coefficients = M.charpoly().coeffs()
    wrong = [k for k, c in enumerate(coefficients) if (-1) ** (n - k) * c < 0]
    if wrong:
        return False, f"not PSD: the coefficient of t^{wrong[0]} in det(tI − G) has the wrong sign"
    if strict and coefficients[0] == 0:
        return False, "singular where it must be positive definite (ε = 0)"
    return True, "PSD"


# C2 and C1 by the interval engine ------------------------------------------------------------

def positivity(s, q, name, condition, result, claim):
    """C2 by the engine's three arguments: each local box around 𝒜 again (V(a) = 0, ∇V(a) = 0
    exactly, the Hessian positive definite in mpmath.iv), every leaf of the stored paving of
    the search box in arithmetics other than the verification's (covered leaves inside those
    local boxes), the exterior re-run."""
    from ..proof.engine import interval_forms
    from ..proof.centred import centred_leaf_failure
    from ..proof.factored import factored_V, factored_leaf_failure
    from ..proof.minimum import lagrangian, near_desired_of

    key = f"quadruples.{name}.conditions.C2.interval_engine"
    engine = table(result.details.get("interval_engine"), key)
    local = local_boxes(q, engine.get("local"), f"{key}.local", claim)
    if local is None:
        return
    box = engine.get("box")
    cq, near = q.compiled(), near_desired_of(q)
    covered = lambda a, b: any(np.all(a >= lo) and np.all(b <= hi) for lo, hi in local)
    multipliers = box.get("multipliers") if isinstance(box, dict) else None
    L = None if multipliers is None else lagrangian(q, _rationals(multipliers, len(q.manifold),
                                                                  f"{key}.box.multipliers"))

    def forms_in(ev):
        forms = interval_forms(q, ev)
        if L is not None:   # paved as L = V − Σλe, which is V on the manifold
            return forms.form([L]), forms.where, centred_leaf_failure(L, q, ev)
        # a leaf F: V's factored form proved it, or its mean value form
        second = (centred_leaf_failure(q.V, q, ev) if factored_V(q) is None
                  else lambda a, b: factored_leaf_failure(q, a, b, strict=True, evaluator=ev))
        return forms.V, forms.where, second
    paved(s, q, box, f"{key}.box", claim, "V > 0" if L is None else "V − Σλe > 0", forms_in, strict=True,
          covered=covered, margin=cq.V, in_region=lambda Z: cq.in_domain(Z) & ~near(Z))
    exterior(s, q, claim, engine.get("outside_box"), f"{key}.outside_box", growth=False)


def growth(s, q, name, condition, result, claim):
    """C1 by the compactified exterior (tᵏV ≥ α > 0 with k ≥ 1 on every region), re-run."""
    key = f"quadruples.{name}.conditions.C1.interval_engine_outside_box"
    exterior(s, q, claim, result.details.get("interval_engine_outside_box"), key, growth=True)


def local_boxes(q, stored, key, claim):
    """The stored box around each point a of the rebuilt 𝒜, proved again: it holds a,
    L(a) = 0 and ∇L(a) = 0 exactly (L = V − Σλe, V on 𝒳), L's Hessian positive definite on
    it in mpmath.iv. The boxes (lo, hi), or None when one fails."""
    from ..proof.engine import interval_forms
    from ..proof.minimum import hessian_form, stationary_lagrangian

    desired = q.compiled().desired
    if not isinstance(stored, list) or len(stored) != len(desired):
        claim.add(CONSISTENCY, BOOK, False, f"{key} must give one box per point of the rebuilt 𝒜 "
                  f"({len(desired)})")
        return None
    boxes, failed = [], []
    for k, (a, box) in enumerate(zip(desired, stored)):
        box = table(box, f"{key}[{k}]")
        lo, hi = (np.array(floats(box.get(side), len(a), f"{key}[{k}].{side}")) for side in ("lower", "upper"))
        L = stationary_lagrangian(q, a)
        if not np.all((lo <= a) & (a <= hi)):
            failed.append(f"{key}[{k}] does not contain the point {named(q, a)} of 𝒜")
        elif L is None:
            failed.append(f"V or ∇V is not exactly 0 at {named(q, a)} (sympy)")
        elif not interval_forms(q, iv()).positive_definite_on(lo, hi, hessian_form(q, L, iv())):
            failed.append(f"the Hessian of V is not positive definite on {key}[{k}] "
                          f"{show_box(lo, hi)} (mpmath.iv)")
        boxes.append((lo, hi))
    claim.add(PROOF, f"{EXACT} and {IV}", not failed, f"around each of the {len(boxes)} point(s) of "
              "𝒜: V(a) = 0 and ∇V(a) = 0 exactly (on a manifold, of V − Σλe), the Hessian positive "
              "definite on the stored box in mpmath.iv, so V > 0 on it off a (Taylor)"
              if not failed else "; ".join(failed))
    return None if failed else boxes
