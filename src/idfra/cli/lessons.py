"""`idfra lessons list|show|forget|export`: the failure patterns runs have learned."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from idfra.cli.app import JsonOption, LessonsOption, app, print_json, stderr, stdout

if TYPE_CHECKING:
    from idfra.lessons import Lesson, LessonStore

lessons_app = typer.Typer(
    help="The lessons database: failure patterns that persist across runs.",
    no_args_is_help=True,
)
app.add_typer(lessons_app, name="lessons")


def open_lessons(path: Path | None) -> LessonStore:
    """The database at ``path`` (or the default), warnings on stderr."""
    from idfra.lessons import LessonStore, default_lessons_path

    return LessonStore(
        path or default_lessons_path(),
        warn=lambda m: stderr.print(f"warning: {m}", highlight=False),
    )


def _when(seconds: float) -> str:
    return time.strftime("%Y-%m-%d %H:%M", time.gmtime(seconds))


@lessons_app.command("list")
def list_command(lessons: LessonsOption = None, json_out: JsonOption = False) -> None:
    """Every lesson, most often seen first."""
    from rich.table import Table

    with open_lessons(lessons) as store:
        found = store.lessons()
        path = store.path
    if json_out:
        print_json({"path": str(path), "lessons": [lesson.to_json() for lesson in found]})
        return
    if not found:
        stdout.print(f"no lessons in {path}")
        return
    table = Table(title=str(path))
    for column in ("id", "seen", "kind", "lesson", "block sets", "last seen"):
        table.add_column(column)
    for lesson in found:
        table.add_row(
            str(lesson.id),
            f"{lesson.count}x",
            lesson.kind,
            lesson.text,
            ", ".join(lesson.blocksets),
            _when(lesson.last_seen),
        )
    stdout.print(table)


def _get(store: LessonStore, lesson_id: int) -> Lesson:
    from idfra.errors import InputError

    lesson = store.get(lesson_id)
    if lesson is None:
        raise InputError(f"{store.path}: no lesson with id {lesson_id} (see idfra lessons list)")
    return lesson


@lessons_app.command("show")
def show_command(
    lesson_id: Annotated[int, typer.Argument(metavar="ID", help="A lesson id from `list`")],
    lessons: LessonsOption = None,
    json_out: JsonOption = False,
) -> None:
    """One lesson with its evidence: run, iteration, block and event."""
    with open_lessons(lessons) as store:
        lesson = _get(store, lesson_id)
    if json_out:
        print_json(lesson.to_json())
        return
    stdout.print(f"lesson {lesson.id} ({lesson.kind}, seen in {lesson.count} iterations)")
    stdout.print(f"  {lesson.text}")
    stdout.print(f"  pattern: {lesson.key}")
    stdout.print(f"  block types: {', '.join(lesson.block_types)}")
    for e in lesson.evidence:
        block = f"step {e.block + 1} ({e.block_name})" if e.block is not None else e.block_name
        stdout.print(
            f"  - {_when(e.seen)}  run {e.run}, iteration {e.iteration}, {block}: "
            f"{e.event} [{e.blockset}]"
        )


@lessons_app.command("forget")
def forget_command(
    lesson_id: Annotated[
        int | None, typer.Argument(metavar="ID", help="A lesson id from `list`")
    ] = None,
    everything: Annotated[bool, typer.Option("--all", help="Forget every lesson")] = False,
    lessons: LessonsOption = None,
    json_out: JsonOption = False,
) -> None:
    """Remove one lesson (or all of them) and its evidence."""
    from idfra.errors import InputError

    if (lesson_id is None) == (not everything):
        raise InputError("idfra lessons forget needs a lesson ID or --all (not both)")
    with open_lessons(lessons) as store:
        if everything:
            removed = store.forget_all()
        else:
            assert lesson_id is not None
            _get(store, lesson_id)
            removed = int(store.forget(lesson_id))
    if json_out:
        print_json({"forgotten": removed})
    else:
        stdout.print(f"forgot {removed} lesson(s)")


@lessons_app.command("export")
def export_command(
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Write to this file")] = None,
    lessons: LessonsOption = None,
    json_out: JsonOption = False,
) -> None:
    """Every lesson with its evidence as one JSON object (stdout, or --out FILE)."""
    from idfra.storage import write_json_atomic

    with open_lessons(lessons) as store:
        data = store.export()
    if out is None:
        print_json(data)
        return
    write_json_atomic(out, data)
    if json_out:
        print_json({"path": str(out), "lessons": len(data["lessons"])})
    else:
        stderr.print(f"wrote {len(data['lessons'])} lesson(s) to {out}", highlight=False)
