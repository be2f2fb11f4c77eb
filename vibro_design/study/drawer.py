"""A study's figure, drawn in a process of its own while the study solves.

Importing matplotlib and drawing the front take about half a second of a default study's
run; the solves hold the interpreter (CasADi/IPOPT), so a thread of this process gains
nothing. On Linux a :class:`ForkedDrawer` forks a process when the study starts: it imports
matplotlib and its PNG writer there, on the other core, while this process solves; when the
tables are ready they are sent to it (:meth:`Drawer.submit`), it draws and writes the figure
while this process writes the tables, and :meth:`Drawer.wait` returns when the file is
written. Elsewhere (no safe ``fork``: see :func:`.executors.start_method`), and for a figure
of a baseline study, a :class:`Drawer` draws in this process when asked.

The process ends with the study: it watches this process and exits when it is gone (a
SIGKILL leaves no process behind), ignores Ctrl-C and dies of SIGTERM
(:func:`.executors.worker_init`), and is ended and reaped when the study ends however it
ends. A failure there is raised here as one :class:`~vibro_design.errors.VibroError`.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import VibroError


def _imports() -> None:
    """What drawing and writing a figure needs (matplotlib's Figure and Agg canvas, the PNG
    writer) and the first look-up of the default font."""
    import matplotlib.figure  # noqa: F401
    import matplotlib.ticker  # noqa: F401
    import PIL.PngImagePlugin  # noqa: F401
    from matplotlib.backends import backend_agg  # noqa: F401
    from matplotlib.font_manager import findfont

    findfont("DejaVu Sans")


def _job(fn, args: tuple, path: Path, what: str | None, fmt: str) -> None:
    """Draw ``fn(*args)`` (a module-level function returning a matplotlib Figure) and write
    it to ``path`` (:func:`.plots.save`)."""
    from .plots import save

    save(fn(*args), path, what, fmt)


class Drawer:
    """Draws in this process: :meth:`submit` notes the figure, :meth:`wait` draws it."""

    def __init__(self):
        self._pending = None

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()
        return False

    def submit(self, fn, args: tuple, path: Path, what: str | None, fmt: str) -> None:
        """Draw ``fn(*args)`` into ``path`` in format ``fmt`` (titled by ``what``)."""
        self._pending = (fn, args, Path(path), what, fmt)

    def wait(self) -> None:
        """Return when the submitted figure is written (raises what drawing raised)."""
        job, self._pending = self._pending, None
        if job is not None:
            _job(*job)

    def close(self) -> None:
        """Release the drawer (a figure not waited for is not drawn)."""
        self._pending = None


class ForkedDrawer(Drawer):
    """Draws in a forked process, started now (it imports matplotlib at once)."""

    def __init__(self, prepare=None):
        from multiprocessing.connection import Pipe

        super().__init__()
        self._path = None
        self._answered = False  # the process answered: it is ending by itself
        here, there = Pipe(duplex=True)
        parent = os.getpid()
        for stream in (sys.stdout, sys.stderr):  # nothing buffered is written twice
            try:
                stream.flush()
            except (OSError, ValueError, AttributeError):
                pass
        pid = os.fork()
        if pid == 0:  # the drawing process: never returns
            here.close()
            _child(there, parent, prepare)
        there.close()
        self.pid, self._conn = pid, here

    def submit(self, fn, args, path, what, fmt):
        self._path = Path(path)
        try:
            self._conn.send((fn, args, self._path, what, fmt))
        except (OSError, EOFError):  # it ended already: wait says how
            pass

    def wait(self):
        if self._path is None:
            return
        path, self._path = self._path, None
        try:
            status, text = self._conn.recv()
            self._answered = True
        except (OSError, EOFError):
            status, text = "died", self._ended()
        if status != "ok":
            raise VibroError(
                f"study: the figure {path} could not be drawn ({text}); the tables are "
                "written (run the study again to draw it)"
            )

    def _ended(self) -> str:
        """How the drawing process ended (it sent no answer)."""
        self._reap(kill=False)
        code = self._status
        if code is not None and code < 0:
            return f"its process was killed by signal {-code}"
        return f"its process ended unexpectedly (status {code})"

    def _reap(self, kill: bool) -> None:
        import signal

        if self.pid is None:
            return
        if kill:
            try:
                os.kill(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        while True:
            try:
                _, st = os.waitpid(self.pid, 0)
                break
            except InterruptedError:
                continue
            except ChildProcessError:
                st = None
                break
        self._status = None if st is None else os.waitstatus_to_exitcode(st)
        self.pid = None

    def close(self):
        """End the process (at once, unless it answered: no figure is wanted, or the study
        is ending) and reap it."""
        if self.pid is None:
            return
        try:
            self._conn.close()
        except OSError:
            pass
        self._reap(kill=not self._answered)


def _child(conn, parent: int, prepare) -> None:
    """The drawing process: import, wait for one figure, draw it, answer; then exit."""
    code, failed = 0, None
    try:
        from .executors import worker_init

        worker_init(parent)
        # streams of its own: another thread of the parent may have held theirs at the fork
        sys.stdout = sys.stderr = open(2, "w", buffering=1, closefd=False)  # noqa: SIM115
        try:
            _imports()
        except Exception as exc:  # noqa: BLE001 (said when the figure is asked for)
            failed = exc
        if failed is None and prepare is not None:
            try:
                prepare[0](*prepare[1])
            except Exception:  # noqa: BLE001 (work done ahead only: the figure does it again)
                pass
        try:
            job = conn.recv()
        except (OSError, EOFError):  # the study needs no figure, or ended
            job = None
        if job is not None:
            try:
                if failed is not None:
                    raise failed
                _job(*job)
                conn.send(("ok", ""))
            except Exception as exc:  # noqa: BLE001 (sent to the study, which raises it)
                conn.send(("error", f"{type(exc).__name__}: {exc}".replace("\n", " ")))
    except BaseException:  # noqa: BLE001 (the study sees the closed pipe and says so)
        code = 1
    finally:
        os._exit(code)


def start(fmt: str | None, prepare=None) -> Drawer:
    """The drawer of a study's figure in format ``fmt`` (None: no figure, nothing started).

    Parameters
    ----------
    fmt : {"png", "svg", "pdf"} or None
    prepare : (callable, tuple), optional
        Called in the drawing process after its imports, while the study solves (work of the
        figure that needs no result, e.g. its axes; a failure there is left to the figure,
        which does that work again).
    """
    from .executors import start_method

    if fmt is None or start_method() != "fork":
        return Drawer()
    try:
        return ForkedDrawer(prepare)
    except OSError:  # no process to be had (a limit on processes): drawn here
        return Drawer()
