"""Start-up time of the command line: median wall time of ``idfra --help``, run as a subprocess.

Side by side in one run: the ``idfra`` script of this environment, ``python -m idfra``, the
floor (an interpreter that imports typer and nothing of idfra), and, with ``--against SRC``,
the same ``python -m idfra --help`` on another source tree (e.g. an older checkout's ``src``).

Run: .venv/bin/python benchmarks/bench_cli_startup.py [--repeats 10] [--against ../main/src]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

MODEL_ENV_PREFIXES = ("OPENAI_", "IDFRA_")


def wall_times(command: list[str], repeats: int, pythonpath: str | None = None) -> list[float]:
    """Seconds per run of ``command`` (output discarded; a failing run is an error)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(MODEL_ENV_PREFIXES)}
    if pythonpath is not None:
        env["PYTHONPATH"] = pythonpath
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(
            command, check=True, stdout=subprocess.DEVNULL, env=env, timeout=60
        )  # bounded: a hung start-up fails the benchmark
        samples.append(time.perf_counter() - start)
    return samples


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--against", type=Path, help="another source tree to time the same way")
    args = parser.parse_args()

    script = Path(sys.executable).with_name("idfra")
    cases: list[tuple[str, list[str], str | None]] = []
    if script.is_file():
        cases.append(("idfra --help", [str(script), "--help"], None))
    cases.append(("python -m idfra --help", [sys.executable, "-m", "idfra", "--help"], None))
    cases.append(("floor: python -c 'import typer'", [sys.executable, "-c", "import typer"], None))
    if args.against is not None:
        cases.append(
            (
                f"python -m idfra --help  [{args.against}]",
                [sys.executable, "-m", "idfra", "--help"],
                str(args.against.resolve()),
            )
        )
    wall_times(cases[0][1], 1)  # warm the file cache and the bytecode
    print(f"median of {args.repeats} runs (min, max), seconds")
    for label, command, pythonpath in cases:
        samples = wall_times(command, args.repeats, pythonpath)
        print(
            f"  {label:<44} {statistics.median(samples):6.3f}  "
            f"({min(samples):.3f}, {max(samples):.3f})"
        )


if __name__ == "__main__":
    main()
