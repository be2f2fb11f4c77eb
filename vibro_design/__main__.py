"""``python -m vibro_design`` is ``vibro-design``."""

import sys

from .cli import console_main, main


def _started_as_this_module() -> bool:
    """The interpreter itself was started as ``python [options] -m vibro_design ...`` (not
    a program that runs this module inside its own process: ``runpy``, IPython's ``%run -m``,
    ``python -m cProfile -m vibro_design``), read from its original command line."""
    args = list(getattr(sys, "orig_argv", [])[1:])
    while args:
        a = args.pop(0)
        if a == "-m":
            return bool(args) and args[0] == "vibro_design"
        if a.startswith("-m"):
            return a[2:] == "vibro_design"
        if a in ("-X", "-W", "--check-hash-based-pycs"):  # an option and its value
            args = args[1:]
        elif a == "-" or not a.startswith("-") or a.startswith("-c"):  # a script, stdin, -c
            return False
    return False


if __name__ == "__main__":
    (console_main if _started_as_this_module() else main)()
