"""Exceptions that the command line turns into one clear line on stderr."""


class VibroError(Exception):
    """Base class of the errors this package raises on purpose."""


class InputError(VibroError, ValueError):
    """Bad input: names the input and the rule it breaks (exit status 2 at the CLI)."""


class ValidityError(VibroError):
    """A result outside the model's validity (tipping, lift-off, unmodelled pattern)."""
