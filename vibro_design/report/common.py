"""What the report's sections share: the mark of an unavailable section and the design of an
optimisation result."""

from __future__ import annotations

from ..design import Design
from ..errors import InputError


def unavailable(reason: str) -> dict:
    """An optional section that the report lists as unavailable, with the reason."""
    return {"available": False, "reason": reason}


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
