"""Reports: the terminal table of a certificate (`table`) and figures of simulated closed loops
(`figures`: paths, distance and θ, V, hybrid arcs). Arcs are written by `synverify.simulation.export`.

Import the submodules directly; importing this package loads nothing heavy.
"""
