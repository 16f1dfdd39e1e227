"""No private attribute of scipy, sympy, numpy or the standard library is read or written by the
package: no import from their underscored modules, and none of the private names it once used
(docs/performance.md says what replaced each)."""

import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "synverify"
FOREIGN = r"(?:scipy|numpy|sympy|os|sys|atexit|gc|concurrent|multiprocessing|threading|pickle|importlib)"
PRIVATE = {
    "an underscored module of a dependency": rf"^\s*(?:from|import)\s+{FOREIGN}(?:\.\w+)*\._\w+",
    "sympy's node._assumptions": r"\._assumptions\b",
    "atexit._run_exitfuncs": r"\b_run_exitfuncs\b",
    "ProcessPoolExecutor._processes": r"\b_processes\b",
    "scipy's stats/_sobol_direction_numbers.npz": r"_sobol_direction_numbers",
    "scipy's Dop853DenseOutput": r"\bDop853DenseOutput\b",
    "an OdeSolver's fun overwritten": r"\bsolver\.fun\s*=",
}
SOURCES = sorted(PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("name", PRIVATE)
def test_no_module_uses(name):
    pattern = re.compile(PRIVATE[name], re.MULTILINE)
    users = [str(path.relative_to(PACKAGE)) for path in SOURCES if pattern.search(path.read_text(encoding="utf-8"))]
    assert users == [], f"{name} in {users}"


def test_the_command_does_not_leave_by_os_exit():
    """os._exit belongs in a forked child (the workers, the report's figures), not in the
    command's own exit path."""
    users = [path.name for path in (PACKAGE / "cli").glob("*.py")
             if re.search(r"\bos\._exit\b", path.read_text(encoding="utf-8"))]
    assert users == []
