"""What the experiment benchmarks (bench_cluster.py, bench_throughput.py) share: the environment
of the driver process they start (no model variables and no Ray address of the caller's). Their
specs build with the three-block set of `tests.small_set`."""

from __future__ import annotations

import os


def driver_env(extra: dict[str, str] | None = None) -> dict[str, str]:
    """This process's environment without OPENAI_* and RAY_ADDRESS, plus ``extra``."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OPENAI_", "RAY_ADDRESS"))}
    return {**env, **(extra or {})}
