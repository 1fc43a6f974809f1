"""The property-based fuzz tests of `tests/fuzz` at full size: 10,000 examples per property.

`make test` runs the same properties with 300 examples each. This prints, per property, the
examples that passed, failed and were rejected by the strategies, and the wall time.
Run: .venv/bin/python benchmarks/fuzz.py [--examples 10000] [-k EXPR]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STATS = re.compile(
    r"^(?P<test>tests/\S+::\S+):\n\s+- during generate phase \((?P<seconds>[\d.]+) seconds\):\n"
    r"\s+- Typical runtimes: [^\n]*\n\s+- (?P<passing>\d+) passing, (?P<failing>\d+) failing, "
    r"and (?P<invalid>\d+) invalid",
    re.M,
)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", type=int, default=10_000)
    parser.add_argument("-k", default=None, help="only the properties pytest -k selects")
    args = parser.parse_args()
    command = [
        sys.executable, "-m", "pytest", "tests/fuzz", "-q", "-p", "no:cacheprovider",
        "--hypothesis-show-statistics", "--timeout", "7200",
    ]  # fmt: skip
    if args.k:
        command += ["-k", args.k]
    env = {**os.environ, "IDFRA_FUZZ_EXAMPLES": str(args.examples)}
    started = time.monotonic()
    done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True)
    elapsed = time.monotonic() - started
    rows = list(STATS.finditer(done.stdout))
    print(f"{'property':<78} {'passed':>7} {'failed':>6} {'rejected':>8} {'seconds':>8}")
    for row in rows:
        name = row["test"].split("::", 1)[1]
        print(
            f"{name:<78} {row['passing']:>7} {row['failing']:>6} {row['invalid']:>8} "
            f"{float(row['seconds']):>8.1f}"
        )
    print(f"{len(rows)} properties, {args.examples} examples each asked, {elapsed:.0f} s in all")
    if done.returncode != 0:
        print(done.stdout[-4000:], done.stderr[-2000:], sep="\n", file=sys.stderr)
    return done.returncode


if __name__ == "__main__":
    sys.exit(main())
