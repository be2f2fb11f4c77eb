"""``vibro-design derive``: the derived equations and the errata table."""

from __future__ import annotations

import click

from .common import design_options, get_design


@click.command("derive")
@design_options
@click.option(
    "--equation",
    "equation",
    default=None,
    metavar="N",
    help="Only equation N (2-22; 16-19 are separate; 14 has two parts) or claim CN "
    "(C1, C2, ...: the paper's claims, case-insensitive).",
)
@click.option("--latex", is_flag=True, help="Print the derived and printed forms as LaTeX.")
@click.option(
    "--fresh", is_flag=True, help="Derive now with sympy instead of reading the cached table."
)
@click.option("--quiet", is_flag=True, help="No progress bar on stderr (with --fresh).")
def derive(design_file, sets, as_json, equation, latex, fresh, quiet):
    """Derived equations (sympy, adopted geometry) against the paper's printed forms, with
    computed verdicts, and the paper's claims checked against the model (with the design)."""
    import json
    import sys

    from ..design import paper_design
    from ..errors import InputError
    from ..symbolic.claims import numeric_claims
    from ..symbolic.codegen import errata_cached
    from .common import warn

    d = get_design(design_file, sets)
    if fresh and not quiet and sys.stderr.isatty():
        _derive_with_progress()
    data = errata_cached(fresh)
    rows = data["equations"]
    try:
        numeric = numeric_claims(d)
    except (ValueError, ArithmeticError):
        # the paper's examples (2250 rpm, 5 um, 0.2 mrad...) do not run on this design
        # (a limit comes first): check the claims on the paper's own design
        from ..limits import limit_words, operating_range

        first = limit_words(operating_range(d, "translation", 0.0).limited_by)
        warn(
            f"the paper's examples do not run on this design ({first} comes first); the "
            "claims are checked on the paper's design"
        )
        numeric = numeric_claims(paper_design())
    claims = sorted(
        [c.as_dict() for c in numeric] + data["symbolic_claims"],
        key=lambda c: int(c["equation"][1:]),
    )
    if equation is not None:
        key = str(equation).strip().lstrip("(").rstrip(")").upper()  # "c3" is claim C3
        known = [r["equation"] for r in rows] + [c["equation"] for c in claims]
        if key not in known:
            eqs = ", ".join(dict.fromkeys(r["equation"] for r in rows))
            raise InputError(
                f"--equation {equation}: no such equation (known: {eqs}; claims C1-C{len(claims)})"
            )
        rows = [r for r in rows if r["equation"] == key]
        claims = [c for c in claims if c["equation"] == key]
    items = rows + claims
    if as_json:
        sys.stdout.write(json.dumps(items, indent=2) + "\n")
        return
    _print(rows, claims, latex)


def _print(rows, claims, latex):
    from rich.table import Table

    from .common import console as make_console

    console = make_console(soft_wrap=True)
    if rows:
        t = Table(title="Errata: derived vs printed (verdicts computed)", title_justify="left")
        for col in ("eq.", "verdict", "what"):
            t.add_column(col)
        for r in rows:
            eq = r["equation"] + (f" {r['part']}" if r["part"] else "")
            t.add_row(eq, r["verdict"], r["title"])
        console.print(t)
        for r in rows:
            eq = r["equation"] + (f" ({r['part']})" if r["part"] else "")
            console.print(f"\n[bold]({eq}) {r['title']}: {r['verdict']}[/bold]", highlight=False)
            key = "_latex" if latex else ""
            console.print(
                f"  derived: {_one_line(r['derived' + key])}", highlight=False, markup=False
            )
            console.print(
                f"  printed: {_one_line(r['printed' + key])}", highlight=False, markup=False
            )
            if r.get("difference") not in (None, "0"):
                diff = r.get("difference_latex") if latex else r["difference"]
                console.print(f"  difference: {_one_line(diff)}", highlight=False, markup=False)
            if r.get("assumption"):
                console.print(f"  assumed: {r['assumption']}", highlight=False, markup=False)
            console.print(f"  note: {r['note']}", highlight=False, markup=False)
            for c in r.get("checks", []):
                mark = "yes" if c["holds"] else "no"
                console.print(f"  check: {c['check']}: {mark}", highlight=False, markup=False)
    if claims:
        t = Table(title="The paper's claims against the model", title_justify="left")
        for col in ("id", "verdict", "claim", "model"):
            t.add_column(col)
        for c in claims:
            t.add_row(c["equation"], c["verdict"], c["printed"], c["derived"])
        console.print(t)
        for c in claims:
            console.print(f"  {c['equation']}: {c['note']}", highlight=False, markup=False)


def _derive_with_progress() -> None:
    """Build the errata table (and the claims) now, one equation at a time, with a progress
    bar on stderr; the table is then cached for :func:`errata_cached`."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from ..symbolic.claims import symbolic_claims
    from ..symbolic.errata import BUILDERS, table

    with Progress(
        "[bold]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=True,
    ) as bar:
        task = bar.add_task("deriving eq. (3)", total=len(BUILDERS) + 1)
        labels = [lb for lb, _ in BUILDERS[1:]] + ["the claims"]

        upcoming = iter(labels)

        def step(_label):
            bar.update(task, advance=1, description=f"deriving {next(upcoming, '')}")

        table(progress=step)
        symbolic_claims()
        bar.advance(task)


def _one_line(text: str) -> str:
    """sympy's multi-line Matrix([...]) printed on one line."""
    return " ".join(str(text).split())
