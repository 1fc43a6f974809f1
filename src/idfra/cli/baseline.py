"""`idfra bloxnet`: the Blox-Net baseline from the command line."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from idfra.cli.app import (
    AgentKind,
    BaseUrlOption,
    BlocksOption,
    JsonOption,
    ModelOption,
    RequestTimeoutOption,
    app,
    model_settings,
    print_json,
    say_unless,
    stderr,
)
from idfra.config import (
    BLOXNET_CANDIDATES,
    BLOXNET_CORRECTIONS,
    BLOXNET_MAX_CANDIDATES,
    BLOXNET_MAX_CORRECTIONS,
)


@app.command("bloxnet")
def bloxnet_command(
    ctx: typer.Context,
    target: Annotated[str, typer.Argument(help="What to build, e.g. 'giraffe'")],
    blocks: BlocksOption,
    candidates: Annotated[
        int,
        typer.Option(
            "--candidates", "-n", min=1, max=BLOXNET_MAX_CANDIDATES, help="Independent designs"
        ),
    ] = BLOXNET_CANDIDATES,
    corrections: Annotated[
        int,
        typer.Option(
            "--corrections",
            "-k",
            min=0,
            max=BLOXNET_MAX_CORRECTIONS,
            help="Correction rounds per design",
        ),
    ] = BLOXNET_CORRECTIONS,
    agent: Annotated[AgentKind | None, typer.Option("--agent", help="llm or offline")] = None,
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    request_timeout: RequestTimeoutOption = None,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Output directory")] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the offline designs")] = 0,
    json_out: JsonOption = False,
) -> None:
    """Blox-Net: N designs, each stability-checked and corrected, rated; the best selected."""
    from idfra.agents.base import Context
    from idfra.agents.factory import choose_agent, llm_client
    from idfra.baseline import BloxNet, LLMCorrector, LLMRater, OfflineCorrector
    from idfra.blocks import load_blockset
    from idfra.errors import InputError, LLMError
    from idfra.storage import create_new_dir, default_run_dir

    target = target.strip()
    if not target:
        raise InputError("TARGET is empty: say what to build, e.g. 'giraffe'")
    blockset = load_blockset(blocks)
    say = say_unless(json_out)
    settings = model_settings(ctx, model=model, base_url=base_url, request_timeout=request_timeout)
    kind = choose_agent(agent, settings, notice=say)
    if out is not None and (out / "bloxnet.json").exists():
        raise InputError(f"{out}: already holds a Blox-Net run; choose another --out")
    # a folder of its own: two runs started in the same second get two
    root = out if out is not None else create_new_dir(default_run_dir(target, kind="bloxnet"))
    context = Context(target=target, blockset=blockset, work_dir=root)

    client = None
    if kind is AgentKind.llm:
        from idfra.agents.llm import LLMDesigner
        from idfra.baseline.bloxnet import SampleTagged

        client = llm_client(settings, root)
        run = BloxNet(
            context,
            designer_for=lambda k: LLMDesigner(SampleTagged(client, f"candidate-{k}")),  # type: ignore[arg-type]
            corrector=LLMCorrector(client),
            rater=LLMRater(client),
            root=root,
            say=say,
        )
    else:
        from idfra.agents.offline import OfflineDesigner

        run = BloxNet(
            context,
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
