"""The package's property suite for any design (``synverify.properties``), run here on the design
under test, so that ``pytest`` (or ``pytest properties``) runs it once next to the
navigation-only modules of this folder."""

from synverify.properties.test_closed_loop import *  # noqa: F401,F403
from synverify.properties.test_definition import *  # noqa: F401,F403
from synverify.properties.test_jumps import *  # noqa: F401,F403
