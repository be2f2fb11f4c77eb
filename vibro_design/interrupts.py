"""Ctrl-C and SIGTERM around CasADi.

CasADi polls Python for signals inside its calls (integrators, IPOPT, even building a
symbolic expression), swallows the exception the handler raises and fails with an error of
its own (a ``RuntimeError``, SUNDIALS' complaint on stderr, or a ``TypeError``). Inside
:func:`held` the two signals are only noted; when the outermost such block ends (each is one
short integration window, one NLP solve or one model build) the noted signal goes to the
handler it would have gone to, so a long run stops with its one line and status (130 or
143) rather than an internal error.

The first held block puts a :class:`_Noting` handler in front of each signal's Python
handler (SIG_DFL and SIG_IGN raise nothing and are left alone); it stays there, handing
every signal outside a held block straight on, so that a held block costs a counter, not
four ``signal.signal`` calls (the simulator makes several per cycle). A handler installed
later (by the user, or by the CLI) is wrapped again at the next block.
"""

from __future__ import annotations

import signal
import threading

_HELD = (signal.SIGINT, signal.SIGTERM)
_DEPTH = [0]  #: held blocks open in the main thread
_NOTED: list[int] = []  #: signals that arrived inside them, in order


class Terminated(KeyboardInterrupt):
    """SIGTERM: unwinds like Ctrl-C (workers stopped, locks released, stored points kept)."""


def on_sigterm(signum, frame):
    """The SIGTERM handler."""
    raise Terminated()


class _Noting:
    """In front of a signal's handler: notes the signal inside a held block, else hands it
    on to ``prev``."""

    def __init__(self, prev):
        self.prev = prev

    def __call__(self, signum, frame):
        if _DEPTH[0]:
            _NOTED.append(signum)
        else:
            self.prev(signum, frame)


def _enter() -> bool:
    """Open a held block (False outside the main thread, where Python runs no handlers)."""
    if threading.current_thread() is not threading.main_thread():
        return False
    for s in _HELD:
        h = signal.getsignal(s)
        # only a Python handler raises into CasADi: SIG_DFL and SIG_IGN are left as they are
        if callable(h) and not isinstance(h, _Noting):
            signal.signal(s, _Noting(h))
    _DEPTH[0] += 1
    return True


def _leave() -> None:
    """Close a held block; the outermost hands the first noted signal on."""
    _DEPTH[0] -= 1
    if _DEPTH[0] or not _NOTED:
        return
    s = _NOTED[0]
    _NOTED.clear()
    h = signal.getsignal(s)
    h = h.prev if isinstance(h, _Noting) else h
    if callable(h):
        h(s, None)


def checkpoint() -> None:
    """A point inside held blocks where stopping is safe (no CasADi call under way): a
    signal noted so far is handed on now, not when the outermost block ends."""
    if _NOTED and threading.current_thread() is threading.main_thread():
        s = _NOTED[0]
        _NOTED.clear()
        h = signal.getsignal(s)
        h = h.prev if isinstance(h, _Noting) else h
        if callable(h):
            h(s, None)


class held:
    """``with held():`` SIGINT and SIGTERM noted, not raised, inside the block; the first
    one noted is handled as it would have been when the outermost block ends."""

    def __enter__(self):
        self._open = _enter()
        return self

    def __exit__(self, exc_type, exc, tb):
        if self._open:
            _leave()
        return False


def through(f, *args, **kwargs):
    """``f(*args, **kwargs)`` (a CasADi call) inside :func:`held`."""
    if not _enter():
        return f(*args, **kwargs)
    try:
        return f(*args, **kwargs)
    finally:
        _leave()
