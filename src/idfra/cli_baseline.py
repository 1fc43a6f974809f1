"""`idfra bloxnet`: the Blox-Net baseline from the command line."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer

from idfra.baseline.bloxnet import (
    DEFAULT_CANDIDATES,
    DEFAULT_CORRECTIONS,
    MAX_CANDIDATES,
    MAX_CORRECTIONS,
)
from idfra.cli import BaseUrlOption, BlocksOption, JsonOption, ModelOption, app, print_json, stderr
from idfra.cli_run import CONFIGURE_HINT, AgentKind, choose_agent
from idfra.config import DEFAULT_MODEL
from idfra.errors import ConfigError, InputError, LLMError


@app.command("bloxnet")
def bloxnet_command(
    target: Annotated[str, typer.Argument(help="What to build, e.g. 'giraffe'")],
    blocks: BlocksOption,
    candidates: Annotated[
        int,
        typer.Option("--candidates", "-n", min=1, max=MAX_CANDIDATES, help="Independent designs"),
    ] = DEFAULT_CANDIDATES,
    corrections: Annotated[
        int,
        typer.Option(
            "--corrections", "-k", min=0, max=MAX_CORRECTIONS, help="Correction rounds per design"
        ),
    ] = DEFAULT_CORRECTIONS,
    agent: Annotated[AgentKind | None, typer.Option("--agent", help="llm or offline")] = None,
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Output directory")] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the offline designs")] = 0,
    json_out: JsonOption = False,
) -> None:
    """Blox-Net: N designs, each stability-checked and corrected, rated; the best selected."""
    from idfra.agents.base import Context
    from idfra.baseline import BloxNet, LLMCorrector, LLMRater, OfflineCorrector
    from idfra.blocks import load_blockset
    from idfra.storage import default_run_dir

    target = target.strip()
    if not target:
        raise InputError("TARGET is empty: say what to build, e.g. 'giraffe'")
    blockset = load_blockset(blocks)
    kind = choose_agent(agent, base_url, quiet=json_out)
    root = out or default_run_dir(target, kind="bloxnet")
    if (root / "bloxnet.json").exists():
        raise InputError(f"{root}: already holds a Blox-Net run; choose another --out")
    ctx = Context(target=target, blockset=blockset, work_dir=root)

    def say(message: str) -> None:
        if not json_out:
            stderr.print(message, highlight=False)

    client = None
    if kind is AgentKind.llm:
        from idfra.agents.llm import LLMDesigner
        from idfra.baseline.bloxnet import SampleTagged
        from idfra.llm import LLMClient

        if not (os.environ.get("OPENAI_API_KEY") or base_url):
            raise ConfigError(CONFIGURE_HINT)
        client = LLMClient(model=model or DEFAULT_MODEL, base_url=base_url, run_dir=root)
        run = BloxNet(
            ctx,
            designer_for=lambda k: LLMDesigner(SampleTagged(client, f"candidate-{k}")),  # type: ignore[arg-type]
            corrector=LLMCorrector(client),
            rater=LLMRater(client),
            root=root,
            say=say,
        )
    else:
        from idfra.agents.offline import OfflineDesigner

        run = BloxNet(
            ctx,
            designer_for=lambda k: OfflineDesigner(seed=seed + k),
            corrector=OfflineCorrector(),
            rater=None,
            root=root,
            say=say,
        )
    try:
        results, selected, reason = run.run(candidates, corrections)
    except LLMError as exc:
        stderr.print(f"error: {exc}", highlight=False)
        raise typer.Exit(1) from None
    summary = run.write_summary(
        results,
        selected,
        reason,
        blockset=blocks,
        agent=kind.value,
        model=client.model if client else None,
        seed=seed,
        corrections=corrections,
        usage=client.usage.model_dump(mode="json") if client else None,
    )
    if json_out:
        print_json(summary)
    else:
        stderr.print(f"output directory: {root}", highlight=False)
        if selected is None:
            stderr.print(reason, highlight=False)
        else:
            stderr.print(f"selected candidate {selected}: {reason}", highlight=False)
            stderr.print(f"final plan: {root / 'final_plan.json'}", highlight=False)
    raise typer.Exit(0 if summary["good"] else 1)
