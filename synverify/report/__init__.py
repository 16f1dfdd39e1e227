"""Reports: the terminal table of a certificate (`table`), the report directory of
``synverify report`` (`page`: HTML, Markdown; `pdf`), its figures (`catalog`: the registry and
how they are drawn; `plots`, `boundary`, `hybrid_time`, `pavings`: one function per figure) and
the figures of simulated closed loops written by ``synverify simulate --out`` (`figures`). Arcs
are written by `synverify.simulation.export`.

Import the submodules directly; importing this package loads nothing heavy.
"""
