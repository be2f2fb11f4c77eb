"""Ctrl-C and SIGTERM around CasADi.

CasADi polls Python for signals inside its calls (integrators, IPOPT, even building a
symbolic expression), swallows the exception the handler raises and fails with an error of
its own (a ``RuntimeError``, SUNDIALS' complaint on stderr, or a ``TypeError``). Inside
:func:`held` the two signals are only noted; when the block ends (each is one short
integration window, one NLP solve or one model build) the noted signal is raised by its own
handler, so a long run stops with its one line and status (130 or 143) rather than an
internal error.
"""

from __future__ import annotations

import os
import signal
import threading
from contextlib import contextmanager

_HELD = (signal.SIGINT, signal.SIGTERM)


class Terminated(KeyboardInterrupt):
    """SIGTERM: unwinds like Ctrl-C (workers stopped, locks released, stored points kept)."""


def on_sigterm(signum, frame):
    """The SIGTERM handler."""
    raise Terminated()


@contextmanager
def held():
    """SIGINT and SIGTERM noted, not raised, inside the block; the first one noted is
    handled as it would have been (its previous handler) when the block ends. Outside the
    main thread (where Python runs no signal handlers) nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    noted: list[int] = []
    old = {s: signal.signal(s, lambda signum, frame: noted.append(signum)) for s in _HELD}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if noted:
            h = old[noted[0]]
            if callable(h):
                h(noted[0], None)
            elif h == signal.SIG_DFL:
                os.kill(os.getpid(), noted[0])


def through(f, *args, **kwargs):
    """``f(*args, **kwargs)`` (a CasADi call) inside :func:`held`."""
    with held():
        return f(*args, **kwargs)
