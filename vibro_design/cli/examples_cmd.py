"""``vibro-design examples [NAME] [--copy]``: the shipped example files."""

from __future__ import annotations

from pathlib import Path

import click

from .common import emit_json, table


@click.command("examples")
@click.argument("name", required=False, metavar="[NAME]")
@click.option("--copy", "do_copy", is_flag=True, help="Copy NAME into --to, to edit it.")
@click.option(
    "--to",
    type=click.Path(path_type=Path),
    default=Path("."),
    show_default=True,
    help="The folder --copy writes into.",
)
@click.option("--force", is_flag=True, help="With --copy: overwrite a file of the same name.")
@click.option("--json", "as_json", is_flag=True, help="One JSON object on stdout.")
def examples(name, do_copy, to, force, as_json):
    """The example studies, path plan and design space shipped with the package.

    Without NAME: list them. With NAME: print the file (or, with --copy, write a copy into
    --to, with any example it refers to). Every command that reads a study or plan file also
    takes an example's bare name: `vibro-design study speed_vs_resolution`.
    """
    from click.core import ParameterSource

    from .. import examples as ex
    from ..errors import InputError

    ctx = click.get_current_context()
    for opt in ("to", "force"):
        if not do_copy and ctx.get_parameter_source(opt) == ParameterSource.COMMANDLINE:
            raise InputError(f"--{opt}: goes with --copy (vibro-design examples NAME --copy)")
    if name is None:
        if do_copy:
            raise InputError("--copy: name the example to copy (vibro-design examples NAME --copy)")
        items = ex.examples()
        if as_json:
            emit_json({"folder": str(ex.folder()), "examples": [e.as_dict() for e in items]})
            return
        rows = [(e.name, f"{e.kind}: {e.description}") for e in items]
        notes = [f"run: {e.command}" for e in items if e.command]
        notes.append("copy one to edit: vibro-design examples NAME --copy")
        table("examples (shipped with vibro-design)", rows, notes)
        return
    e = ex.get(name)
    if not do_copy:
        text = e.path.read_text(encoding="utf-8")
        if as_json:
            emit_json({**e.as_dict(), "text": text})
        else:
            click.echo(text, nl=False)
        return
    if not to.is_dir():
        why = "a file, not a folder" if to.exists() else "no such folder"
        raise InputError(f"--to {to}: {why}")
    needed = [e, *ex.references(e)]
    clash = [to / x.path.name for x in needed if (to / x.path.name).exists()]
    if clash and not force:
        raise InputError(f"--copy: {clash[0]} exists (--force overwrites it)")
    written = ex.copy(name, to, force=True)
    if as_json:
        emit_json({**e.as_dict(), "written": [str(p) for p in written]})
        return
    for p in written:
        click.echo(f"wrote {p}")
    if e.command:
        click.echo(f"run it: {e.command.replace(e.name, str(written[0]))}")
