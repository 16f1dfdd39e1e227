"""Reports of simulated closed loops: PNG figures of paths, distance and θ, V, and hybrid arcs.

Arcs themselves are written to CSV/JSON by `synverify.simulation.export`.
"""

from .figures import (
    CONTROLLER_COLORS,
    plot_distance_and_theta,
    plot_hybrid_arc,
    plot_lyapunov,
    plot_paths,
)

__all__ = [
    "CONTROLLER_COLORS",
    "plot_distance_and_theta",
    "plot_hybrid_arc",
    "plot_lyapunov",
    "plot_paths",
]
