"""Simulation of hybrid closed loops: a HyEQ-compatible hybrid-equation solver on scipy's solve_ivp."""

from .arc_checks import ArcCheck, ArcRule, Finding, check_against_data, check_hybrid_time_domain
from .arcs import FlowSegment, HybridArc, HybridSolution, TerminationCause
from .hybrid import HybridSystem, Priority, solve_hybrid

__all__ = [
    "ArcCheck",
    "ArcRule",
    "Finding",
    "FlowSegment",
    "HybridArc",
    "HybridSolution",
    "HybridSystem",
    "Priority",
    "TerminationCause",
    "check_against_data",
    "check_hybrid_time_domain",
    "solve_hybrid",
]
