"""Command-line options of the closed-loop motor drive (``simulate``, ``plan``, ``tune``),
the table rows of its figures, and the verdict whether it held the speed to the precision
delta_omega (:func:`held_row`, :func:`warn_speed_not_held`): only as a closed loop, its
feedback running on the steady hold (``feedback_closed`` of the figures); a sensor that
cannot measure the commanded speed at all is refused before the run
(:func:`check_sensor_speed`)."""

from __future__ import annotations

import math
import re

import click

from .common import parse_fraction, seed_option, warn


def parse_rate(text, name: str = "--sample-rate") -> float:
    """'2kHz', '500Hz', '2000' (a bare number is Hz; also MHz, GHz) -> [Hz]."""
    from ..errors import InputError
    from ..units import parse

    x = parse(text, "frequency", name)
    if not x > 0:
        raise InputError(f"{name} {text}: must be > 0 Hz")
    return x


def sensor_help() -> str:
    """The help of --sensor, its defaults from :class:`~vibro_design.simulate.sensor.Encoder`
    and :class:`~vibro_design.simulate.sensor.BackEMF` (imported when the help is shown)."""
    from ..simulate.sensor import FORMS, RESOLVE_FRACTION, BackEMF, Encoder
    from ..units import frequency_text, time_text

    enc, bemf = Encoder(), BackEMF()
    jitter = time_text(enc.jitter, "", "u") if enc.jitter else "none"
    noise = f"{bemf.noise:g}" if bemf.noise else "none"
    return (
        f"{FORMS}. T: each encoder edge's RMS timing noise [s], e.g. 1us (default "
        f"{jitter}); F: the clock [Hz] of the timer that time-stamps the edges, e.g. 10MHz "
        f"or 500kHz (default {frequency_text(enc.clock_hz)}); W: the back-EMF estimate's RMS "
        f"noise [rad/s] (default {noise}). Each option once. An encoder's clock period and "
        f"jitter must each be at most {RESOLVE_FRACTION:g} of its edge interval "
        "2π/(COUNTS·ω) at the commanded speed, a back-EMF estimate's noise at most "
        f"{RESOLVE_FRACTION:g} of that speed (else refused)."
    )


class _LazyHelpOption(click.Option):
    """An option whose help is made when it is shown (``help_fn()``), so that a library
    constant it quotes is imported then, not when the command's module is."""

    def __init__(self, *args, help_fn, **kwargs):
        super().__init__(*args, **kwargs)
        self.help_fn = help_fn

    def get_help_record(self, ctx):
        if self.help is None:
            self.help = self.help_fn()
        return super().get_help_record(ctx)


#: --speed-control's help per command: what its default is, and the motors it runs
_SWITCH_HELP = {
    "simulate": "Closed-loop speed and phase control of the DC motors: pi, a sampled PI loop "
    "per motor on a shared phase reference, or none (default). pi drives the DC motors: "
    "--motor defaults to dc, and --motor ideal and --voltage are refused.",
    "plan": "Closed-loop speed and phase control of the DC motors: pi, a sampled PI loop per "
    "motor on a shared phase reference, or none (default: the plan file's [simulation] "
    'speed_control, else none). pi needs --motor dc (or the plan\'s motor = "dc").',
}


def speed_control_options(with_switch: bool = True, with_gains: bool = True, command: str = "plan"):
    """``--speed-control none|pi`` (optional) and the loop's settings.

    Parameters
    ----------
    with_switch : bool
        Offer ``--speed-control`` and ``--model-error`` (``simulate``, ``plan``).
    with_gains : bool
        Offer the gains ``--kp``, ``--ki``, ``--k-phase``; ``tune``, which searches them,
        leaves them out (an option a command would refuse is not offered).
    command : str
        The command offering ``--speed-control``, ``"simulate"`` or ``"plan"``: its help
        says that command's default (a plan's comes from its file).
    """

    def deco(f):
        opts = [
            seed_option("Seed of the sensor noise"),
        ]
        if with_switch:  # simulate, plan: the simulated motor off the controller's model
            opts.append(
                click.option(
                    "--model-error",
                    default="0",
                    show_default=True,
                    metavar="FRACTION",
                    help="The simulated DC motor differs from the controller's model by this "
                    "(10%: friction and rotor inertia 10 % larger, torque constant 10 % "
                    "smaller; negative: the reverse).",
                )
            )
        opts += [
            click.option(
                "--feedforward/--no-feedforward",
                default=True,
                show_default=True,
                help="Per-turn feed-forward of the eccentric's gravity torque m g r sin(theta).",
            ),
            click.option(
                "--sensor",
                cls=_LazyHelpOption,
                help_fn=sensor_help,
                default="encoder:12",
                show_default=True,
                metavar="SENSOR",
            ),
            click.option(
                "--sample-rate",
                default="2kHz",
                show_default=True,
                metavar="RATE",
                help="Controller sampling rate [Hz], e.g. 2kHz or 500Hz (a bare number is "
                "Hz; zero-order hold between samples).",
            ),
        ]
        if with_gains:
            opts += [
                click.option(
                    "--k-phase",
                    type=float,
                    default=None,
                    metavar="GAIN",
                    help="Phase-loop gain [1/s] (default: crossover / 6).",
                ),
                click.option(
                    "--ki",
                    type=float,
                    default=None,
                    metavar="GAIN",
                    help="Integral gain [V/rad] (default: kp x crossover / 4).",
                ),
                click.option(
                    "--kp",
                    type=float,
                    default=None,
                    metavar="GAIN",
                    help="Proportional gain [V s/rad] (default: crossover min(f_s / 40, "
                    "pi/4 over the sensor's lag)).",
                ),
            ]
        if with_switch:
            opts.append(
                click.option(
                    "--speed-control",
                    type=click.Choice(["none", "pi"]),
                    default=None,
                    help=_SWITCH_HELP[command],
                )
            )
        for o in opts:
            f = o(f)
        return f

    return deco


def build_speed_control(kp, ki, k_phase, sample_rate, sensor, feedforward, seed, model_error="0"):
    """The library's :class:`SpeedControl` from the options; an error of --sensor or
    --model-error quotes the text as typed (``--model-error 200%``), not its SI value."""
    from ..errors import InputError
    from ..simulate.control import SpeedControl
    from .common import as_typed

    me = parse_fraction(model_error, "--model-error")
    if not abs(me) < 0.5:
        raise InputError(f"--model-error {model_error}: must lie in (-50%, 50%), i.e. (-0.5, 0.5)")
    try:
        return SpeedControl(
            kp=kp,
            ki=ki,
            k_phase=k_phase,
            sample_rate=parse_rate(sample_rate),
            sensor=_sensor(sensor),
            feedforward=feedforward,
            seed=seed,
            model_error=me,
        )
    except InputError as exc:  # the rate said as typed (2000000000, not its SI value)
        if getattr(exc, "param", None) == "sample_rate":
            raise as_typed(exc, "--sample-rate", sample_rate) from None
        raise


def check_sensor_speed(ctrl, sensor: str, omega: float) -> None:
    """Refuse (one line, exit 2) a --sensor that cannot measure the commanded speed omega
    [rad/s] (:meth:`~vibro_design.simulate.control.SpeedControl.check_sensor`: an encoder
    whose clock period or jitter is not well below its edge interval there, a back-EMF noise
    not well below the speed), said of the text as typed."""
    from ..errors import InputError

    try:
        ctrl.check_sensor(omega)
    except InputError as exc:
        raise InputError(f"--sensor {sensor}: {str(exc).split(': ', 1)[-1]}") from None


def _sensor(text: str):
    """:func:`parse_sensor` of --sensor; a value it refuses is named as typed
    (``--sensor encoder:12:jitter=-1us: jitter must be >= 0 s``), not in SI."""
    from ..errors import InputError
    from ..simulate.sensor import parse_sensor

    try:
        return parse_sensor(text)
    except InputError as exc:
        msg = str(exc)
        for prefix in ("sensor: ", f"sensor {text!r}: "):  # the library's
            if msg.startswith(prefix):
                rule = re.sub(r"\s*\(got [^()]*\)$", "", msg.removeprefix(prefix))
                break
        else:
            raise
        raise InputError(f"--sensor {text}: {rule}") from None


def loop_rows(fig: dict) -> list[tuple[str, str]]:
    """Table rows of the closed-loop figures (:func:`loop_figures`); a figure the run did
    not reach (no steady hold) is "—", a zero never signed."""
    from .. import fmt

    pct = lambda x: fmt.fixed(x, 3, "%", 100.0)  # noqa: E731
    deg = lambda x: "—" if fmt.missing(x) else fmt.fixed(x, 3, "", 180.0 / math.pi) + "°"  # noqa: E731
    ripple = fig["speed_ripple"]
    return [
        ("speed control", fig["description"]),
        (
            "speed error (steady)",
            f"RMS {pct(fig['speed_error_rms'])}, largest {pct(fig['speed_error_max'])} "
            f"({fmt.num(fig['speed_error_max_rad_s'])} rad/s)"
            if not fmt.missing(fig["speed_error_max"])
            else "— (no steady hold)",
        ),
        (
            "in-turn speed ripple",
            "— (no whole steady revolution)" if fmt.missing(ripple) else f"±{pct(ripple)}",
        ),
        (
            "largest speed error in a hold",
            pct(fig["hold_speed_error_max"]) + " (end of ramp incl.)",
        ),
        (
            "phase error between motors",
            f"largest {deg(fig['phase_error_max_rad'])}, RMS {deg(fig['phase_error_rms_rad'])}",
        ),
        ("feedback (steady samples)", _feedback_text(fig)),
        (
            "voltage (all motors)",
            f"{fmt.fixed(fig.get('voltage_min_V', math.nan), 3)} to "
            f"{fmt.fixed(fig.get('voltage_max_V', math.nan), 3, 'V')}, saturated "
            f"{fig.get('saturated_fraction', 0.0):.1%} of the samples",
        ),
    ]


def _feedback_text(fig: dict) -> str:
    """How much of the steady hold the feedback ran on, in words (``feedback_fraction``)."""
    from .. import fmt

    fb = fig.get("feedback_fraction")
    if fmt.missing(fb):
        return "— (no steady hold)"
    share = fmt.fixed(fb, 1, "%", 100.0)
    if fig.get("feedback_closed"):
        return f"the speed estimate fed the loop at {share} of them"
    return (
        f"NOT closed: the speed estimate fed the loop at only {share} of them (the drive ran "
        "on its feed-forward)"
    )


def _open_words(fig: dict) -> str:
    """The verdict's words for a loop that kept within the precision but whose feedback did
    not run (``feedback_closed`` false): the share of the steady samples it ran on and what
    that means."""
    from .. import fmt
    from ..simulate.loopfigures import FEEDBACK_MIN

    fb = fig.get("feedback_fraction")
    share = fmt.fixed(fb, 1, "%", 100.0)
    return (
        f"the feedback ran on only {share} of the steady samples (a closed loop runs on "
        f"{fmt.fixed(FEEDBACK_MIN, 0, '%', 100.0)} at least): the sensor's speed estimate was "
        f"{'never valid' if fb == 0 else 'valid at too few of them'} and the drive ran on its "
        "feed-forward in between, so the speed error within delta_omega "
        f"({_steady_error(fig)}) is not the loop's doing"
    )


def _open_loop(fig: dict, delta_omega: float) -> bool:
    """Whether the speed is within ``delta_omega`` [rad/s] but not by the loop: its feedback
    did not run (``feedback_closed`` false; an error above it is the verdict's own)."""
    from ..simulate.loopfigures import speed_held

    err = fig.get("speed_error_max_rad_s", math.nan)
    return speed_held(fig, delta_omega) is False and err <= delta_omega


def _precision(delta_omega: float) -> str:
    """'5 rpm (0.5236 rad/s)', and the ``tune`` file it came from, if any."""
    from .. import fmt
    from .common import delta_omega_source

    src = delta_omega_source()
    text = f"{fmt.precision_rpm(delta_omega)} ({fmt.num(delta_omega)} rad/s)"
    return text if src is None else f"{text} from {src['file']}"


def held_row(fig: dict, delta_omega: float) -> tuple[str, str]:
    """The table row of :func:`~vibro_design.simulate.loopfigures.speed_held`: whether the
    largest steady speed error [rad/s] is within the precision ``delta_omega`` [rad/s]."""
    from ..simulate.loopfigures import speed_held

    held = speed_held(fig, delta_omega)
    label = "speed held (to delta_omega)"
    if held is None:
        return label, "— (no steady hold)"
    if _open_loop(fig, delta_omega):
        return label, f"NO (not a closed loop): {_open_words(fig)}"
    err = _steady_error(fig)
    if held:
        return label, f"yes: largest steady error {err}, within {_precision(delta_omega)}"
    return label, f"NO: largest steady error {err}, above {_precision(delta_omega)}"


def _steady_error(fig: dict) -> str:
    """The largest steady speed error [rad/s] in words ("not finite: the speed ran away")."""
    from .. import fmt

    x = fig.get("speed_error_max_rad_s")
    return "not finite (the speed ran away)" if fmt.missing(x) else f"{fmt.num(x)} rad/s"


def warn_speed_not_held(fig: dict, delta_omega: float, source: str = "--delta-omega") -> bool:
    """Warn (one line) when the loop did not hold the speed to the precision
    ``delta_omega`` [rad/s] (:func:`~vibro_design.simulate.loopfigures.speed_held`), given
    by ``source`` (an option, or a plan file's key), or kept within it with its feedback not
    running (no closed loop: the sensor's estimate valid at too few samples); whether it warned (the
    command then exits with status 3)."""
    from .. import fmt
    from ..simulate.loopfigures import speed_held

    if speed_held(fig, delta_omega) is not False:
        return False
    if _open_loop(fig, delta_omega):
        warn(
            f"the speed loop did not close: {_open_words(fig)}; the run is no test of the "
            "loop (a sensor that measures the commanded speed: a faster encoder clock, less "
            "jitter, less back-EMF noise)"
        )
        return True
    err = _steady_error(fig)
    rel = fmt.fixed(fig.get("speed_error_max"), 3, "%", 100.0)
    fb = ""
    if fig.get("feedback_closed") is False:  # the sensor's estimate seldom valid as well
        share = fmt.fixed(fig.get("feedback_fraction"), 1, "%", 100.0)
        fb = f" (its feedback ran on only {share} of the steady samples: the estimate seldom valid)"
    warn(
        f"the speed loop does not hold the speed: its largest steady speed error, {err}"
        + ("" if rel == "—" else f" ({rel})")
        + f"{fb}, is above the speed-control "
        f"precision delta_omega = {_precision(delta_omega)} ({source}, the precision the "
        "design's resolution assumes); the motion is not that of the commanded speed (a "
        "finer --sensor, or gains from `vibro-design tune`, may hold it)"
    )
    return True


def warn_not_judged(fig: dict, option: str = "--duration") -> bool:
    """Warn (one line) when a run had no steady hold to judge the loop by (the figures'
    ``judged_after_s``: it ended within the revolution after its ramp), with the shortest
    ``option`` that would be judged; whether it warned."""
    from .. import fmt

    after = fig.get("judged_after_s")
    if fmt.missing(after):
        return False
    shortest = math.ceil(after * 1e4 - 1e-6) / 1e4  # up to 0.1 ms: longer than the bound
    warn(
        "the run is too short to judge the speed loop: its hold ends before a steady "
        "revolution (the first after the spin-up is left out), so speed held is not judged; "
        f"a {option} above {fmt.duration(shortest, 1)} would be judged"
    )
    return True


class progress_bar:
    """A transient rich progress bar on stderr for long runs, on terminals only (a pipe or a
    log gets nothing, so an error stays one line); ``quiet`` or ``show=False``: none.

    ``with progress_bar("simulating", 45.0, quiet) as update:`` gives ``update(done)`` (or
    None when no bar is shown).
    """

    def __init__(self, label: str, total: float, quiet: bool, show: bool = True, unit: str = ""):
        self.label, self.total, self.unit = label, total, unit
        self.on, self.bar = show and not quiet, None

    def __enter__(self):
        if not self.on:
            return None
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        console = Console(stderr=True)
        if not console.is_terminal:
            return None
        cols = [TextColumn(self.label), BarColumn()]
        if self.unit:
            cols.append(TextColumn(f"{{task.completed:.1f}} / {{task.total:.1f}} {self.unit}"))
        self.bar = Progress(*cols, TimeRemainingColumn(), console=console, transient=True)
        self.bar.start()
        task = self.bar.add_task(self.label, total=self.total)
        return lambda done: self.bar.update(task, completed=min(done, self.total))

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()
        return False


#: the loop's own options (all but --speed-control)
LOOP_OPTIONS = ("kp", "ki", "k_phase", "sample_rate", "sensor", "feedforward", "model_error")


def warn_unused_loop_options(closed: bool, also: tuple[str, ...] = ()) -> None:
    """Without the speed loop, its options given on the command line do nothing: say so (a
    warning line) rather than ignore them. ``also``: the command's own options that serve
    the loop only (``simulate``'s ``delta_omega``, the precision the loop is judged by)."""
    from click.core import ParameterSource

    ctx = click.get_current_context(silent=True)
    if closed or ctx is None:
        return
    given = [
        p
        for p in (*LOOP_OPTIONS, *also)
        if ctx.get_parameter_source(p) == ParameterSource.COMMANDLINE
    ]
    if given:
        flags = ", ".join("--" + p.replace("_", "-") for p in given)
        warn(f"{flags}: the speed loop's settings, unused without --speed-control pi")
