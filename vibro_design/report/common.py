"""What the report's sections share: the mark of an unavailable section, the design of an
optimisation result, the keys of a mode's metrics and how the report prints its speeds and
steps."""

from __future__ import annotations

from .. import fmt
from ..design import Design
from ..errors import InputError


# the report's numbers: four significant digits with their trailing zeros (4.800 mm/s beside
# 11.75 mm/s, 259.0 nm), one rule for every section, so that a number reads the same wherever
# it stands (the command line's tables drop the zeros: vibro_design.fmt)
def speed_text(x, mode: str) -> str:
    """A velocity [m/s] or angular velocity [rad/s] as the report prints it."""
    return fmt.speed(x, mode, zeros=True)


def step_text(x, mode: str) -> str:
    """A step [m] or [rad] as the report prints it."""
    return fmt.step(x, mode, zeros=True)


def length_text(x) -> str:
    """A length [m] as the report prints it."""
    return fmt.length(x, zeros=True)


def speed_edge(speed_error: dict | None, sign: str) -> str:
    """The slowest (``sign`` "−") or fastest ("+") actual speed at a commanded omega as a
    formula: "ω(1 − 2%)", "ω + 30 rpm" (an absolute speed error), "ω(1 − e)" when the
    tolerances are not known (``speed_error``: {"tolerance", "relative"}, as
    :meth:`Uncertainty.describe <vibro_design.robust.uncertainty.Uncertainty.describe>`
    gives it)."""
    if not speed_error:
        return f"ω(1 {sign} e)"
    if speed_error["relative"]:
        return f"ω(1 {sign} {fmt.percent(speed_error['tolerance'])})"
    return f"ω {sign} {fmt.precision_rpm(speed_error['tolerance'])}"


def unavailable(reason: str) -> dict:
    """An optional section that the report lists as unavailable, with the reason."""
    return {"available": False, "reason": reason}


def metric_keys(mode: str) -> tuple[str, str, str]:
    """The keys of the step at omega_max, the speed and the resolution in a mode's numbers
    (:meth:`vibro_design.metrics.Performance.to_dict`, the ``range --json`` keys)."""
    from ..metrics import UNITS

    step_u, speed_u = UNITS[mode]
    speed = "velocity_max" if mode == "translation" else "angular_velocity_max"
    return f"step_max_{step_u}", f"{speed}_{speed_u}", f"resolution_{step_u}"


def design_from_result(result: dict) -> Design:
    """The optimum of an ``OptResult.to_json()`` dict as a :class:`Design` (InputError when
    the dict is not one)."""
    if not isinstance(result, dict) or not isinstance(result.get("design"), dict):
        raise InputError(
            "result_file: not an optimisation result (no 'design' table)", "result_file"
        )
    from ..optimise.result import design_of

    try:
        d = design_of(result)
        d = d.replace(name=d.name or f"optimum ({result.get('objective', '?')})")
    except (TypeError, ValueError, AttributeError) as exc:
        raise InputError(f"result_file: bad design values ({exc})", "result_file") from None
    except InputError as exc:
        raise InputError(f"result_file: {exc}", "result_file") from None
    return d


def value_sources(design_file=None, sets=()) -> dict[str, dict]:
    """Where each design parameter of a report came from: the design file (the keys its
    ``[design]`` table gives), ``--set`` (overriding the file) or, for the rest, the paper
    preset (Table 2, r = 2 mm).

    Parameters
    ----------
    design_file : path, optional
        The design file, already read by :func:`vibro_design.designfile.read` (so valid).
    sets : sequence of str
        The ``NAME=VALUE`` items of ``--set``, as typed.

    Returns
    -------
    dict
        parameter -> ``{"kind": "preset" | "file" | "set", "detail": str}`` (the file's
        name, the ``--set`` item; "" for the preset).
    """
    from ..design import PARAMETERS, parse_file

    in_file: set[str] = set()
    if design_file is not None:
        data, _ = parse_file(design_file)
        table = data.get("design", data)
        in_file = {k for k in table if k in PARAMETERS} if isinstance(table, dict) else set()
    typed = {s.split("=", 1)[0].strip(): s.strip() for s in sets if "=" in s}
    out = {}
    for key in PARAMETERS:
        if key in typed:
            out[key] = {"kind": "set", "detail": typed[key]}
        elif key in in_file:
            out[key] = {"kind": "file", "detail": str(design_file)}
        else:
            out[key] = {"kind": "preset", "detail": ""}
    return out


def result_sources(result: dict) -> dict[str, dict]:
    """Where each design parameter of an optimisation result came from: the optimiser for
    a free variable (its ``bounds``), the design space for the others.

    Returns
    -------
    dict
        parameter -> ``{"kind": "optimiser", "detail": [lo, hi]}`` (the bounds [SI]) or
        ``{"kind": "space", "detail": the space's name}``.
    """
    from ..design import PARAMETERS

    bounds = result.get("bounds") if isinstance(result.get("bounds"), dict) else {}
    settings = result.get("settings") if isinstance(result.get("settings"), dict) else {}
    space = str(settings.get("space") or "the optimiser's")
    out = {}
    for key in PARAMETERS:
        b = bounds.get(key)
        if isinstance(b, list | tuple) and len(b) == 2:
            out[key] = {"kind": "optimiser", "detail": [float(b[0]), float(b[1])]}
        else:
            out[key] = {"kind": "space", "detail": space}
    return out
