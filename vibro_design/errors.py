"""Exceptions that the command line turns into one clear line on stderr.

The library speaks of *parameters*, not of command-line flags: an :class:`InputError` about
one parameter starts its message with the parameter's name as the library spells it
(``delta_omega: must be > 0 [rad/s]``) and carries that name in ``param``. The command line
(:mod:`vibro_design.cli`) shows it as the option the user typed (``--delta-omega: ...``,
``--set mu: ...``); a parameter named inside the text is quoted `` `margin` `` and shown
the same way. A message about a file names the file and the key path itself.
"""


class VibroError(Exception):
    """Base class of the errors this package raises on purpose."""


class InputError(VibroError, ValueError):
    """Bad input: names the input and the rule it breaks (exit status 2 at the CLI).

    Parameters
    ----------
    message : str
        One line. When ``param`` is given the message starts with it.
    param : str, optional
        The parameter the message is about (library spelling: ``delta_omega``, ``mu``).
    """

    def __init__(self, message: str, param: str | None = None):
        super().__init__(message)
        self.param = param if param and str(message).startswith(param) else None


class ValidityError(VibroError):
    """A result outside the model's validity (tipping, lift-off, unmodelled pattern), or one
    the model does not confirm (an optimum it disagrees with): exit status 3 at the CLI."""


class SolverError(VibroError):
    """A numerical solver failed to reach an answer (exit status 4 at the CLI): nothing is
    returned as a result."""
