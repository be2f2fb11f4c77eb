"""Command line: ``vibro-design COMMAND``.

Commands are registered by import path and loaded only when called, so that ``--help`` stays
fast: no heavy library is imported at start-up.
"""

from __future__ import annotations

import sys

import click

#: command name -> (module:function, one-line help). Add new commands here.
COMMANDS: dict[str, tuple[str, str]] = {
    "check": (
        "vibro_design.cli.check_cmd:check",
        "Monte Carlo check of a design under tolerances.",
    ),
    "derive": ("vibro_design.cli.derive_cmd:derive", "Derived equations and the errata table."),
    "range": (
        "vibro_design.cli.range_cmd:range_",
        "Operating range: slip, onset, tipping, lift-off.",
    ),
    "cycle": ("vibro_design.cli.cycle_cmd:cycle_", "Steady per-cycle motion at one speed."),
    "optimise": (
        "vibro_design.cli.optimise_cmd:optimise_",
        "Optimal design by NLP (CasADi + IPOPT): the main job.",
    ),
    "study": (
        "vibro_design.cli.study_cmd:study",
        "Run a study file: Pareto front of speed vs resolution.",
    ),
    "inverse": ("vibro_design.cli.inverse_cmd:inverse", "Motor speed for a desired step (eq. 22)."),
    "plan": (
        "vibro_design.cli.plan_cmd:plan",
        "Run a path plan: schedule, simulation, pose error.",
    ),
    "report": ("vibro_design.cli.report_cmd:report", "Design report PDF (Typst)."),
    "examples": ("vibro_design.cli.examples_cmd:examples", "The shipped example files."),
    "simulate": (
        "vibro_design.cli.simulate_cmd:simulate_",
        "Time-domain simulation of the 3-DOF platform.",
    ),
    "tune": ("vibro_design.cli.tune_cmd:tune", "Speed-loop gains for a speed-error target."),
}


#: the subcommand being run (set when click resolves it), for naming its options in errors
_RUNNING: dict = {}


class PipeClosed(Exception):
    """stdout's reader went away while a command wrote (``vibro-design ... | head``)."""


class Interrupted(BaseException):  # noqa: N818 (a signal, as KeyboardInterrupt)
    """A Ctrl-C or SIGTERM (its ``KeyboardInterrupt``, ``args[0]``) that ended a command."""


class LazyGroup(click.Group):
    """A click group whose commands are imported on first use."""

    def resolve_command(self, ctx, args):
        given = args[0] if args else ""
        if given and not given.startswith("-") and given not in COMMANDS:
            import difflib

            close = difflib.get_close_matches(given, COMMANDS, n=2, cutoff=0.6)
            if close:  # `optimize`: the command of that spelling, named
                ctx.fail(f"No such command {given!r} (did you mean {' or '.join(close)}?).")
        name, cmd, rest = super().resolve_command(ctx, args)
        _RUNNING["command"] = cmd
        return name, cmd, rest

    def make_context(self, info_name, args, parent=None, **extra):
        """The group's context; its own --help and --version print here, so a broken pipe
        is left as :class:`PipeClosed` here too (see :meth:`invoke`)."""
        try:
            return super().make_context(info_name, args, parent, **extra)
        except BrokenPipeError:
            raise PipeClosed from None

    def invoke(self, ctx):
        """The command; a broken pipe leaves it as :class:`PipeClosed` (click would turn it
        into exit status 1, which this command line keeps for internal errors), a Ctrl-C or
        SIGTERM as :class:`Interrupted` (click would print a blank line first)."""
        try:
            return super().invoke(ctx)
        except BrokenPipeError:
            raise PipeClosed from None
        except KeyboardInterrupt as exc:
            raise Interrupted(exc) from exc

    def list_commands(self, ctx):
        return sorted(COMMANDS)

    def get_command(self, ctx, name):
        if name not in COMMANDS:
            return None
        import importlib

        path, _ = COMMANDS[name]
        module, attr = path.split(":")
        return getattr(importlib.import_module(module), attr)

    def format_commands(self, ctx, formatter):
        rows = [(name, COMMANDS[name][1]) for name in self.list_commands(ctx)]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="vibro-design", prog_name="vibro-design")
def cli():
    """Design vibration-motor mini-robots (SI units inside; units allowed on input).

    Every command but examples takes --design FILE.toml and repeated --set NAME=VALUE
    (r=2mm, M=30g, mu=0.5); every command takes --json. Without --design the paper's design
    (Table 2, r = 2 mm) is used.
    """


def flag_for(param: str) -> str:
    """How the user wrote a library parameter on this command line: the running command's
    option of that name (``delta_omega`` -> ``--delta-omega``), ``--set NAME`` for a design
    parameter, else the name itself."""
    if param == "setting":  # a NAME=VALUE of --set
        return "--set"
    cmd = _RUNNING.get("command")
    for p in getattr(cmd, "params", ()):
        if p.name == param and isinstance(p, click.Option):
            longs = [o for o in p.opts if o.startswith("--")]
            return (longs or p.opts)[0]
    from ..design import PARAMETERS

    if param in PARAMETERS:
        return f"--set {param}"
    return param


def message(exc: Exception) -> str:
    """The one-line text of an error, with library parameters shown as options: the leading
    parameter of an :class:`InputError`, and every parameter quoted as `` `name` `` in the
    text (``ask with a smaller `margin` `` -> ``ask with a smaller --margin``)."""
    import re

    text = str(exc).replace("\n", " ")
    param = getattr(exc, "param", None)
    if param and text.startswith(param):
        text = flag_for(param) + text[len(param) :]
    return re.sub(r"`([A-Za-z_][A-Za-z0-9_]*)`", lambda m: flag_for(m.group(1)), text)


def main(argv: list[str] | None = None) -> None:
    """Run a command line (``argv``; default ``sys.argv``) and raise ``SystemExit`` with its
    status: one line on stderr and status 2 for bad input, 3 for a result outside the
    model's validity (or not confirmed by it), 4 for a solver that failed, 1 for an internal
    error (a bug); no traceback. The process stays its caller's (see :func:`console_main`)."""
    sys.exit(_status(argv, own_process=False))


def console_main() -> None:
    """The ``vibro-design`` command's own process (the installed script; ``python -m
    vibro_design``): the command line ``sys.argv``, then the process ends at once
    (:func:`_exit_now`). Code that runs a command inside its own process calls :func:`main`,
    which raises ``SystemExit`` and leaves the process to its caller."""
    code = _status(None, own_process=True)
    _exit_now(code)
    sys.exit(code)


def _status(argv: list[str] | None, own_process: bool) -> int:
    """Run the command line and return its exit status (:func:`main`). ``own_process``: the
    process is the command's own, which ignores a late Ctrl-C or SIGTERM once its status is
    decided; otherwise the caller's SIGTERM handler is restored."""
    import os
    import signal
    import threading
    import warnings

    from .. import provenance
    from ..interrupts import on_sigterm

    provenance.set_command(["vibro-design", *(sys.argv[1:] if argv is None else argv)])
    _RUNNING.clear()
    if sys.stdout is None:  # started with stdout closed (``vibro-design ... >&-``)
        if sys.stderr is not None:
            click.echo("vibro-design: error: standard output is closed: nothing can be "
                       "written (give it a file or a pipe)", err=True)  # fmt: skip
        return 2
    in_main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGTERM, on_sigterm) if in_main else None
    code = 1
    try:
        with warnings.catch_warnings():
            # numpy's floating-point warnings are no message for a user: results outside the
            # model are reported as such (exit 3), never as raw warnings
            warnings.simplefilter("ignore", RuntimeWarning)
            code = _run(argv)
            if code != PIPE_CLOSED:
                sys.stdout.flush()  # the buffered output, here: its reader may have gone
    except BrokenPipeError:
        code = PIPE_CLOSED
    except Exception as exc:
        if os.environ.get("VIBRO_DESIGN_DEBUG"):
            raise
        text = f"{type(exc).__name__}: {exc}".replace("\n", " ")
        click.echo(
            f"vibro-design: internal error: {text} (a bug: please report it with the command "
            "line; VIBRO_DESIGN_DEBUG=1 shows the traceback)",
            err=True,
        )
        code = 1
    finally:
        if code == PIPE_CLOSED:
            _quiet_stdout()
        if in_main and own_process:
            # the process's own command line, its work done and its status decided: a late
            # Ctrl-C or SIGTERM (while the process ends) changes nothing of either
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
        elif in_main:
            signal.signal(signal.SIGTERM, old)
    return code


def _exit_now(code: int) -> None:
    """End this process now, its work done and its status decided. The atexit handlers run
    and every stream is flushed, Python's and C's; the interpreter's teardown (freeing every
    module's objects, the C++ libraries' destructors) is skipped. Returns, for an ordinary
    exit, outside the main thread, while a thread that the interpreter would wait for still
    runs, while a profiler, a tracer or a debugger watches, or with ``VIBRO_DESIGN_DEBUG``
    set."""
    import atexit
    import os
    import threading

    run_exitfuncs = getattr(atexit, "_run_exitfuncs", None)
    main_thread = threading.main_thread()
    waited = [t for t in threading.enumerate() if t is not main_thread and not t.daemon]
    if (
        run_exitfuncs is None
        or threading.current_thread() is not main_thread
        or any(t.is_alive() for t in waited)
        or _watched()
        or os.environ.get("VIBRO_DESIGN_DEBUG")
    ):
        return
    run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):  # a closed pipe or stream: nothing to add
            pass
    try:  # what a C extension wrote through stdio (IPOPT's log, printf)
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except Exception:  # noqa: BLE001 (no C library to name: nothing buffered there)
        pass
    os._exit(code)


def _watched() -> bool:
    """A profiler, tracer or debugger is attached (``sys.setprofile``, ``sys.settrace``, or
    a ``sys.monitoring`` tool on Python 3.12 and later)."""
    if sys.gettrace() is not None or sys.getprofile() is not None:
        return True
    mon = getattr(sys, "monitoring", None)
    return mon is not None and any(mon.get_tool(i) is not None for i in range(6))


#: exit status when the reader of stdout went away (``vibro-design ... | head``): 128 +
#: SIGPIPE, as a shell reports a command ended by it; nothing is printed
PIPE_CLOSED = 141


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush into the closed pipe
    (of output still buffered) neither fails nor prints."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # no real stdout (a test's capture): nothing to flush
        pass


def _run(argv) -> int:
    """Run the command line; the exit status (see :func:`main`)."""
    from ..errors import InputError, SolverError, ValidityError, VibroError
    from ..interrupts import Terminated

    try:
        rv = cli.main(args=argv, prog_name="vibro-design", standalone_mode=False)
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except click.exceptions.NoArgsIsHelpError as exc:  # `vibro-design` alone: the help
        click.echo(exc.ctx.get_help())
        return 0
    except Interrupted as exc:  # one line; on a terminal after the "^C" it echoed
        if _isatty(sys.stderr):
            click.echo(err=True)
        sig = exc.args[0]
        word, code = ("terminated", 143) if isinstance(sig, Terminated) else ("interrupted", 130)
        click.echo(f"vibro-design: {word}", err=True)
        return code
    except click.exceptions.Abort as exc:  # click turns Ctrl-C (and SIGTERM) into Abort
        if isinstance(exc.__cause__, Terminated):
            click.echo("vibro-design: terminated", err=True)
            return 143
        what = "interrupted" if isinstance(exc.__cause__, KeyboardInterrupt) else "aborted"
        click.echo(f"vibro-design: {what}", err=True)
        return 130
    except click.ClickException as exc:
        msg = exc.format_message().replace("\n", " ")
        ctx = getattr(exc, "ctx", None)
        where = f" {ctx.info_name}" if ctx is not None and ctx.parent is not None else ""
        click.echo(f"vibro-design{where}: error: {msg}", err=True)
        return 2
    except InputError as exc:
        click.echo(f"vibro-design: error: {message(exc)}", err=True)
        return 2
    except ValidityError as exc:
        click.echo(f"vibro-design: outside the model's validity: {message(exc)}", err=True)
        return 3
    except SolverError as exc:
        click.echo(f"vibro-design: solver failed: {message(exc)}", err=True)
        return 4
    except VibroError as exc:
        click.echo(f"vibro-design: error: {message(exc)}", err=True)
        return 2
    except (BrokenPipeError, PipeClosed):  # stdout's reader went away (`| head`): not ours
        return PIPE_CLOSED
    except OSError as exc:  # a file named on the command line that cannot be used
        where = f"{exc.filename}: " if exc.filename else ""
        click.echo(f"vibro-design: error: {where}{exc.strerror or exc}", err=True)
        return 2
    except Terminated:
        click.echo("vibro-design: terminated", err=True)
        return 143
    except KeyboardInterrupt:
        click.echo("vibro-design: interrupted", err=True)
        return 130
    except SystemError as exc:
        # a signal whose handler raised while C code called back into Python (numpy taking
        # a CasADi matrix: "returned a result with an exception set") is still that signal
        sig = _signal_in(exc)
        if sig is None:
            raise
        word, code = ("terminated", 143) if isinstance(sig, Terminated) else ("interrupted", 130)
        click.echo(f"vibro-design: {word}", err=True)
        return code
    return rv if isinstance(rv, int) else 0


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def _signal_in(exc: BaseException) -> KeyboardInterrupt | None:
    """The Ctrl-C or SIGTERM (a ``KeyboardInterrupt``) that ``exc`` was raised from, if any."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None
