"""Options, parsing and output shared by the commands."""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path

import click

from .. import fmt
from ..design import Design, apply_settings, paper_design, physical_warnings
from ..errors import InputError
from ..units import parse


class Quantity(click.ParamType):
    """A click parameter with units, converted to SI (a bare number is SI).

    Parameters
    ----------
    dimension : str
        The unit's dimension (``angular_speed``, ``angle``, ...).
    ok : callable, optional
        A rule on the SI value, True when it holds; a value that breaks it is refused as the
        user typed it (``--omega -100rpm: must be a speed > 0``), not in SI.
    rule : str
        What the message says of such a value.
    """

    def __init__(self, dimension: str, ok=None, rule: str = ""):
        self.dimension = dimension
        self.name = dimension.replace("_", " ")
        self.ok, self.rule = ok, rule

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            return value
        name = f"--{param.name.replace('_', '-')}" if param is not None else "value"
        try:
            v = parse(value, self.dimension, name)
        except InputError as exc:
            raise InputError(str(exc)) from None
        if self.ok is not None and not (math.isfinite(v) and self.ok(v)):
            raise InputError(f"{name} {value}: {self.rule}")
        return v


def design_options(f):
    """--design FILE, --set NAME=VALUE (repeatable), --json."""
    f = click.option(
        "--json", "as_json", is_flag=True, help="One JSON object on stdout (SI keys)."
    )(f)
    f = click.option(
        "--set",
        "sets",
        multiple=True,
        metavar="NAME=VALUE",
        help="Change a parameter, units allowed: r=2mm, M=30g, mu=0.4, a=0.1.",
    )(f)
    f = click.option(
        "--design",
        "design_file",
        type=click.Path(dir_okay=False, path_type=Path),
        default=None,
        metavar="FILE.toml",
        help="Design file (default: the paper's design, Table 2 with r = 2 mm).",
    )(f)
    return f


def quiet_option(f):
    """--quiet: no progress on stderr."""
    return click.option("--quiet", "-q", is_flag=True, help="No progress on stderr.")(f)


def parse_fraction(text, name: str) -> float:
    """'10%' or 0.1 -> 0.1."""
    t = str(text).strip()
    try:
        v = float(t[:-1]) / 100.0 if t.endswith("%") else float(t)
    except ValueError:
        raise InputError(f"{name} {text!r}: must be a fraction like 0.1 or 10%") from None
    if not math.isfinite(v):
        raise InputError(f"{name} {text!r}: must be finite")
    return v


def _check_margin(ctx, param, value):
    """--margin: a fraction (0.05) or a percentage (5%), in [0, 1)."""
    from ..settings import check_margin

    if value is None:
        return None
    v = parse_fraction(value, "--margin")
    try:
        return check_margin(v)
    except InputError as exc:
        if getattr(exc, "param", None) != "margin":
            raise
        typed = as_typed(exc, "--margin", value)
        if "%" not in str(value) and 1.0 <= v < 100.0:  # a percentage without its sign
            typed = InputError(f"{typed} (a fraction: {v:g} % is {v / 100:g} or {v:g}%)")
        raise typed from None


def as_typed(exc: InputError, option: str, typed: str) -> InputError:
    """A library's refusal (``"name value: rule"``) said of the option and the text the user
    typed (``--margin 200%: must lie in [0, 1)``, not ``margin 2``): the rule stays the
    library's."""
    return InputError(f"{option} {typed}: {str(exc).split(': ', 1)[-1]}")


def _check_delta_omega(ctx, param, value):
    from ..settings import check_delta_omega

    return None if value is None else check_delta_omega(value)


def seed_option(what: str, most: int | None = None):
    """--seed SEED: an integer (default 0) seeding the command's random draws, ``what`` its
    help; refused, one line, below 0 (NumPy's seeds) or above ``most``."""
    from ..errors import InputError

    rule = f"an integer in [0, {most}]" if most is not None else "an integer >= 0"

    def check(ctx, param, value):
        if value is not None and (value < 0 or (most is not None and value > most)):
            raise InputError(f"--seed {value}: must be {rule}")
        return value

    return click.option("--seed", type=int, default=0, show_default=True, metavar="SEED",
                        callback=check, help=f"{what}: {rule}.")  # fmt: skip


def margin_option(default: float | None = 0.05, help: str | None = None):
    """--margin: omega_max = (1 - margin) x the first limit; checked to lie in [0, 1)."""
    return click.option(
        "--margin",
        type=str,
        metavar="FRACTION",
        default=default,
        show_default=default is not None,
        callback=_check_margin,
        help=help
        or "Safety margin below the first limit: omega_max = (1 - margin) * limit (0.05 or 5%).",
    )


class _DeltaOmega(click.ParamType):
    """--delta-omega: a speed (``5rpm``) or the JSON that ``vibro-design tune`` wrote."""

    name = "speed or tune.json"

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            return value
        text = str(value).strip()
        if text.lower().endswith(".json") or Path(text).is_file():
            v, source = _delta_omega_from_tune(Path(text))
            if ctx is not None:
                ctx.meta[_DELTA_OMEGA_SOURCE] = source
            click.echo(
                f"vibro-design: note: delta_omega {v:.4g} rad/s ({v * 30 / math.pi:.4g} rpm) "
                f"from {text}: the worst speed error of {source['controller']}",
                err=True,
            )
            missed = _missed_target(source)
            if missed:
                warn(missed)
            return v
        try:
            return parse(text, "angular_speed", "--delta-omega")
        except InputError as exc:
            raise InputError(f"{exc} (or the JSON file of `vibro-design tune --json`)") from None


_DELTA_OMEGA_SOURCE = "vibro_design.delta_omega_source"


def _delta_omega_from_tune(path: Path) -> tuple[float, dict]:
    """delta_omega [rad/s] and where it came from, out of a ``tune --json`` file."""
    if not path.is_file():
        raise InputError(f"--delta-omega {path}: no such file")
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"--delta-omega {path}: not a JSON file ({exc})") from None
    key = "delta_omega_rad_s"
    if not isinstance(data, dict) or key not in data:
        raise InputError(
            f"--delta-omega {path}: no key {key} (give the output of `vibro-design tune --json`)"
        )
    v = data[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not (math.isfinite(v) and v > 0):
        raise InputError(f"--delta-omega {path}: {key} {v!r} is not a speed > 0 [rad/s]")
    source = {
        "file": str(path),
        "controller": data.get("controller", "a closed-loop drive"),
        "design": data.get("design"),
        "speed_error_max": data.get("speed_error_max"),
        "speed_error_max_rad_s": data.get("speed_error_max_rad_s"),
        "meets_target": data.get("meets_target"),
    }
    return float(v), source


def _missed_target(source: dict, option: str = "--delta-omega") -> str | None:
    """The warning for a ``tune`` file whose tune missed its target (``meets_target`` given
    and not true: false, or a text such as "false"), else None. Its speed error is still
    what that drive reaches, a true precision, only not the one its tune was asked for:
    used as given, and said (not refused)."""
    if source.get("meets_target") in (True, None):  # met, or a file that does not say
        return None
    err = source.get("speed_error_max")
    reached = (
        f", worst speed error {err:.3%}"
        if isinstance(err, int | float) and not isinstance(err, bool) and math.isfinite(err)
        else ""
    )
    return (
        f"{option} {source['file']}: its tune missed its target (meets_target "
        f"{json.dumps(source['meets_target'])}"
        f"{reached}); used as the precision that drive reaches"
    )


def delta_omega_source() -> dict | None:
    """Where this command's --delta-omega came from: None for a speed given as such, else
    the ``tune`` file, its controller and its speed error (for the command's JSON/table)."""
    ctx = click.get_current_context(silent=True)
    return None if ctx is None else ctx.find_root().meta.get(_DELTA_OMEGA_SOURCE)


def precision_text(delta_omega: float) -> str:
    """'5 rpm (0.5236 rad/s), given' or '18.7 rpm (...) from tune.json: the worst speed error
    of <controller>': the speed-control precision and where it came from, for tables."""
    src = delta_omega_source()
    text = f"{delta_omega * 30 / math.pi:.4g} rpm ({delta_omega:.4g} rad/s)"
    if src is None:
        return text + ", given"
    return f"{text} from {src['file']}: the worst speed error of {src['controller']}"


def delta_omega_option(help: str | None = None):
    """--delta-omega: the speed-control precision (5 rpm), checked to be > 0; or the JSON of
    ``vibro-design tune`` (its ``delta_omega_rad_s``: the worst speed error the tuned
    closed-loop drive achieves over the operating range; :func:`delta_omega_source` says
    which controller)."""
    return click.option(
        "--delta-omega",
        type=_DeltaOmega(),
        default="5rpm",
        show_default=True,
        callback=_check_delta_omega,
        help=help
        or "Speed-control precision used for the resolution: a speed, or the JSON file of "
        "`vibro-design tune --json` (its achieved worst speed error).",
    )


def get_design(design_file: Path | None, sets) -> Design:
    """The design from --design and --set (the paper preset when no file is given)."""
    return get_design_file(design_file, sets)[0]


def get_design_file(design_file: Path | None, sets):
    """:func:`get_design`, and the design file read whole, every table checked against the
    design used (:func:`vibro_design.designfile.read`, :meth:`~.DesignFile.check`), or None
    without a file: (Design, DesignFile or None)."""
    from ..designfile import read

    df = read(design_file) if design_file is not None else None
    d = apply_settings(df.design if df is not None else paper_design(), list(sets))
    if df is not None:
        df.check(d)  # its speeds and tolerances against the design used (after --set)
    for w in physical_warnings(d):
        warn(w)
    return d, df


def _clean(x):
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if hasattr(x, "item") and not isinstance(x, str):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, float) and x == 0.0:
        return 0.0  # no negative zero
    return x


def emit_json(data: dict) -> None:
    """One JSON object on stdout; non-finite numbers become null."""
    sys.stdout.write(json.dumps(_clean(data), indent=2) + "\n")


def console(**kwargs):
    """A rich ``Console`` (its keyword arguments) whose broken pipe (stdout's reader gone:
    ``vibro-design ... | head``) raises BrokenPipeError, which the command line ends quietly
    with its own status (:data:`vibro_design.cli.PIPE_CLOSED`): rich's own handler exits
    with status 1, which this command line keeps for internal errors."""
    return _console_class()(**kwargs)


@functools.cache
def _console_class():
    """:func:`console`'s class, made once (rich imported on first use)."""
    from rich.console import Console

    class _Console(Console):
        def on_broken_pipe(self) -> None:
            self.quiet = True
            raise BrokenPipeError

    return _Console


def table(title: str, rows: list[tuple[str, str]], notes: list[str] | None = None) -> None:
    """A readable two-column table on stdout (rich)."""
    from rich.markup import escape
    from rich.table import Table

    t = Table(title=title, show_header=False, title_justify="left", box=None, pad_edge=False)
    t.add_column(style="bold")
    t.add_column()
    for k, v in rows:
        t.add_row(escape(str(k)), escape(str(v)))  # text, not markup: "[tipping]" stays
    out = console(soft_wrap=True)
    out.print(t)
    for n in notes or []:
        out.print(escape(str(n)))


def warn(msg: str) -> None:
    """A warning line on stderr."""
    click.echo(f"vibro-design: warning: {msg}", err=True)


def example_or_file(path, kind: str) -> Path:
    """A ``kind`` file, or the shipped example a bare name names
    (:func:`vibro_design.examples.resolve`); a warning line when a file ``NAME.toml`` here
    is left aside for the example of that name."""
    from ..examples import local_copy, resolve

    got = resolve(path, kind)
    local = local_copy(path)
    if local is not None:
        warn(f"{path}: the shipped {kind} example {path} runs, not the file {local} here "
             f"(give {local} to run that file)")  # fmt: skip
    return got


def replacing(path, option: str) -> None:
    """Say, before it happens, that ``option``'s existing file is replaced (a warning line)."""
    if path is not None and Path(path).is_file():
        warn(f"{option} {path}: replacing the existing file")


def rpm_str(omega: float) -> str:
    """'2250.0 rpm (235.62 rad/s)' or '—' for non-finite."""
    return fmt.speed_rpm(omega)
