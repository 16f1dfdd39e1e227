"""One shallow exception tree; each class also inherits the matching builtin."""

__all__ = ["SynverifyError", "ParameterError", "ModelError"]


class SynverifyError(Exception):
    """Base class of every error synverify raises on purpose."""


class ParameterError(SynverifyError, ValueError):
    """A parameter file or value breaks a rule; the message names the key.

    Parameters
    ----------
    key : str
        Dotted key of the offending entry, e.g. ``"barrier.r_s"``.
    rule : str
        The rule that was broken, phrased so it suggests the fix.
    value : object, optional
        The offending value, shown in the message.
    """

    def __init__(self, key, rule, value=None):
        self.key, self.rule, self.value = key, rule, value
        shown = "" if value is None else f" (got {value!r})"
        super().__init__(f"{key}: {rule}{shown}")


class ModelError(SynverifyError, ValueError):
    """A quadruple is ill-formed (wrong shapes, unknown symbols)."""
