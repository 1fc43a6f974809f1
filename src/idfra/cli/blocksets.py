"""`idfra blocksets`: the bundled block sets and what they hold."""

from __future__ import annotations

from rich.table import Table

from idfra.cli.app import JsonOption, app, print_json, stdout


@app.command("blocksets")
def blocksets_command(json_out: JsonOption = False) -> None:
    """List the bundled block sets with their contents."""
    from idfra.blocks import bundled_names, load_blockset

    sets = [load_blockset(name) for name in bundled_names()]
    if json_out:
        print_json({s.name: s.to_json() for s in sets})
        return
    table = Table("block set", "blocks", "contents")
    for block_set in sets:
        contents = ", ".join(f"{t.count}× {t.label}" for t in block_set.types)
        table.add_row(block_set.name, str(block_set.total_blocks), contents)
    stdout.print(table)
