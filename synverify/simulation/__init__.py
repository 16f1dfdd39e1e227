"""Simulation of hybrid closed loops: a HyEQ-compatible hybrid-equation solver on scipy's solve_ivp."""

from .hybrid import (
    ArcCheck,
    ArcRule,
    Finding,
    FlowSegment,
    HybridArc,
    HybridSolution,
    HybridSystem,
    Priority,
    TerminationCause,
    check_against_data,
    check_hybrid_time_domain,
    solve_hybrid,
)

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
