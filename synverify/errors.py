"""One shallow exception tree for the mistakes a *user* can make; each class also inherits the
matching builtin, so ``except ValueError`` (or ``OSError``) keeps working.

:class:`SynverifyError` is raised on purpose, for bad input only: the command line turns it into
exit code 2 and its one-line message (``<key or option>: <rule> (got <value>)``). Any other
exception escaping synverify is a bug in synverify (exit code 4, with the traceback); see
``docs/verdicts.md``.

=====================  ==========================  ==============================================
class                  also a                      raised for
=====================  ==========================  ==============================================
:class:`ParameterError`  :class:`ValueError`       a parameter file or value that breaks a rule
:class:`UserCodeError`   :class:`ValueError`       a user's own code (a design's builder or
                                                   module) raised or called ``sys.exit``; its
                                                   exception is the ``__cause__``
:class:`OptionError`     :class:`ValueError`       a command-line option that breaks a rule
:class:`OutputError`     :class:`OSError`          an output path (``--json``, ``--out``) that
                                                   cannot be written
:class:`ModelError`      :class:`ValueError`       an ill-formed quadruple: the message names the
                                                   field (``Quadruple('hybrid').Theta``), states
                                                   the rule and shows the value
=====================  ==========================  ==============================================
"""

__all__ = ["SynverifyError", "ParameterError", "UserCodeError", "OptionError", "OutputError", "ModelError"]

_SHOWN = 80
"""At most this many characters of an offending value are shown in a message."""


def _one_line(text) -> str:
    """``text`` with every line break and other control character made visible, so that a
    message is exactly one line whatever the input contained."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def shown(value) -> str:
    """The ``repr`` of ``value``, one line, cut to a readable length (a value can be a table of
    a thousand entries, an integer of 400 digits or an array nested 500 deep)."""
    try:
        text = repr(value)
    except (RecursionError, ValueError):  # ValueError: int too large for str()
        text = f"<{type(value).__name__}>"
    text = _one_line(text)
    return text if len(text) <= _SHOWN else text[: _SHOWN - 1] + "…"


class SynverifyError(Exception):
    """Base class of every error synverify raises on purpose (a user's mistake, never a bug)."""


class _KeyedError(SynverifyError):
    """A rule broken by the value of a named key or option: message ``key: rule (got value)``.

    Parameters
    ----------
    key : str
        What is wrong: the dotted key of a parameter file (``"barrier.r_s"``), a section
        (``"smooth"``), a command-line option (``"--x0"``) or a file path.
    rule : str
        The rule that was broken, phrased so it suggests the fix.
    value : object, optional
        The offending value, shown (``repr``, shortened) in the message.
    """

    def __init__(self, key, rule, value=None):
        self.key, self.rule, self.value = key, rule, value
        shown_value = "" if value is None else f" (got {shown(value)})"
        super().__init__(f"{_one_line(key)}: {_one_line(rule)}{shown_value}")

    def __str__(self):
        return self.args[0]


class ParameterError(_KeyedError, ValueError):
    """A parameter file or value breaks a rule; the message names the key (``docs/format.md``)."""


class UserCodeError(ParameterError):
    """A user's own code failed (a builder raised, or called ``sys.exit``): still their mistake,
    one line; the exception it raised is kept as ``__cause__`` (``--debug`` prints its traceback)."""


class OptionError(_KeyedError, ValueError):
    """A command-line option (or a missing or surplus argument) breaks a rule; the message
    names the option."""


class OutputError(_KeyedError, OSError):
    """An output path given on the command line cannot be written; checked before any work."""


class ModelError(_KeyedError, ValueError):
    """A quadruple is ill-formed (a wrong type, shape or value, unknown symbols): ``key`` names
    the field, ``rule`` says what it must be (and so how to fix it), ``value`` is what it was.
    A single argument is a whole message (``ModelError("smooth: …")``)."""

    def __init__(self, key, rule=None, value=None):
        if rule is None:
            self.key, self.rule, self.value = key, None, value
            SynverifyError.__init__(self, _one_line(key))
        else:
            super().__init__(key, rule, value)
