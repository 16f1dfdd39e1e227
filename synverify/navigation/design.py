"""The paper's navigation instance (§IV) as a :class:`~synverify.design.Design`.

Its hooks add what the instance knows: the exact region where T holds for the smooth and
backstepping quadruples, what the sublevel sets guarantee about clearance, the paper's
sufficient conditions (S), its confirmation starts and the places where the paper's data and
formulas disagree.
"""

from __future__ import annotations

from ..design import Design

__all__ = ["NavigationDesign", "build_design"]


class NavigationDesign(Design):
    """Navigation around one obstacle: the quadruples of Prop. 3, Prop. 4 and Prop. 2."""

    name = "navigation"
    has_proofs = True

    def build(self, parameters):
        from .model import build_quadruples
        from .params import parse_parameters

        self.params = parse_parameters(parameters)
        return build_quadruples(self.params, self.proofs)

    @property
    def smooth(self):
        return self.quadruples.get("smooth")

    @property
    def backstepping(self):
        return self.quadruples.get("backstepping")

    def annotate(self, name, results):
        from . import analysis
        from .certify import clearance

        exact = {"hybrid": None, "smooth": analysis.smooth_tangent_radius(self.params),
                 "backstepping": 0.0}[name]
        results["T"].details.update(clearance=clearance(self), holds_within_exact=exact)

    def summary(self, name, results):
        from .certify import safety_summary

        return [safety_summary(self.params, name, results["T"], results["T"].details["clearance"])]

    def confirmation_starts(self, q, count, critical_points, seed=0):
        from .scenarios import confirmation_starts

        return confirmation_starts(q, self.params, count, critical_points, seed)

    def starts_before_checks(self, q, count, seed=0):
        """The hand-picked starts (those of the first ``count`` that are admissible), when no
        sampled start is needed: they use the critical point of the closed form (Lemma 3's ray),
        not Ψ's; only sampled starts lie next to Ψ's."""
        import numpy as np

        starts = self.confirmation_starts(q, count, np.zeros((0, q.n + q.r)), seed)
        return None if any(label.startswith("sampled_") for label in starts) else starts

    def annotate_confirmation(self, name, confirmation):
        from .certify import with_clearance

        return with_clearance(self.params, confirmation)

    def sufficient(self, results):
        from .sufficient import check_sufficient

        a1 = next((results[n]["A1"] for n in ("smooth", "backstepping") if n in results), None)
        direct = {"c_kappa": None if a1 is None else a1.details.get("c_kappa")}
        for name, key in (("hybrid", "gap"), ("smooth", "gap_smooth"), ("backstepping", "gap_backstepping")):
            if name in results:
                direct[key] = results[name]["C4"].details.get("gap")
        return check_sufficient(self.params, direct)

    def paper_notes(self):
        from .certify import paper_notes

        return paper_notes()


def build_design(params, proofs=True) -> NavigationDesign:
    """The :class:`NavigationDesign` of a :class:`~synverify.navigation.params.NavigationParameters`."""
    return NavigationDesign(params.to_toml_dict(), proofs=proofs)
