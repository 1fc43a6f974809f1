"""Per-iteration figures of the IDfRA loop: model calls, tokens, images, cost, time split.

Runs the loop twice on the giraffe: with the offline agents, and with the LLM agents against
the scripted Chat Completions server of the test suite (a real HTTP server on 127.0.0.1;
its token counts are estimates: 4 characters per token, 85 per image). Costs use gpt-4o
prices. Run: .venv/bin/python benchmarks/bench_loop.py [--iterations 3]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.fake_openai_server import FakeOpenAIServer, by_temperature  # noqa: E402

from idfra.agents.llm import llm_agents  # noqa: E402
from idfra.agents.offline import offline_agents  # noqa: E402
from idfra.llm import LLMClient  # noqa: E402
from idfra.pipeline import Loop, RobotBuilder, RunConfig, RunStore  # noqa: E402

LEGS = [(-32.5, 22.5), (32.5, 22.5), (-32.5, -22.5), (32.5, -22.5)]


def giraffe(with_z: bool) -> list[dict]:
    def block(name, dims, x, y, z):
        position = {"x": x, "y": y, **({"z": z} if with_z else {})}
        return {
            "name": name,
            "shape": "cuboid",
            "dimensions": dict(zip("xyz", dims, strict=True)),
            "color": [0.85, 0.65, 0.3, 1],
            "position": position,
            "yaw": 0,
        }

    blocks = [block(f"leg {i}", (25, 25, 50), x, y, 25) for i, (x, y) in enumerate(LEGS)]
    blocks += [
        block("body", (90, 70, 20), 0, 0, 60),
        block("neck", (25, 25, 50), 32.5, 0, 95),
        block("head", (25, 25, 25), 32.5, 0, 132.5),
        block("tail", (25, 25, 25), -32.5, 0, 82.5),
    ]
    return blocks


FEEDBACK = json.dumps(
    {
        "unavailable_blocks": "none",
        "missing_block_impact": "none",
        "resemblance": "a giraffe-like quadruped",
        "suggestions": ["lengthen the neck"],
    }
)


def print_figures(title: str, store: RunStore, iterations: int) -> None:
    print(f"\n{title}")
    print(
        f"{'iter':>4} {'calls':>5} {'in tok':>7} {'out tok':>7} {'images':>6} {'cost $':>8} "
        f"{'model s':>7} {'sim s':>6} {'render s':>8} {'total s':>7}"
    )
    for index in range(iterations):
        meta = json.loads((store.iteration_dir(index) / "iteration.json").read_text())
        f = meta["extras"]["figures"]
        s = f["seconds"]
        print(
            f"{index:>4} {f['calls']:>5.0f} {f['input_tokens']:>7.0f} {f['output_tokens']:>7.0f} "
            f"{f['images_sent']:>6.0f} {f['cost_usd']:>8.4f} {s['agents']:>7.2f} "
            f"{s['build']:>6.2f} {s['render']:>8.2f} {s['total']:>7.2f}"
        )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--iterations", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        config = RunConfig(
            target="giraffe",
            blockset="giraffe",
            iterations=args.iterations,
            agent="offline",
            gif=False,
        )
        store = RunStore(Path(tmp) / "offline")
        Loop(config, offline_agents(), RobotBuilder(), store).run()
        print_figures("offline agents (model time = agents' rule time)", store, args.iterations)

        script = by_temperature(
            {
                0.5: json.dumps(giraffe(False)),
                0.25: json.dumps(giraffe(True)),
                0.4: FEEDBACK,
                0.0: '{"winner": "B"}',
            }
        )
        with FakeOpenAIServer(default=script) as server:
            store = RunStore(Path(tmp) / "llm")
            client = LLMClient(
                model="gpt-4o", base_url=server.url, api_key="sk-bench", run_dir=store.root, env={}
            )
            config = config.model_copy(update={"agent": "llm", "model": "gpt-4o"})
            Loop(config, llm_agents(client), RobotBuilder(), store).run()
            print_figures("LLM agents, scripted server on 127.0.0.1", store, args.iterations)


if __name__ == "__main__":
    main()
