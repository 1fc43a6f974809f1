"""Report speed: a 10-iteration offline run's report, written and opened in headless Chromium.

Prints the time to write the HTML, its size, and the load-event time of the page (navigation
start to the end of the load event, as the browser measures it) over several opens.

Run: .venv/bin/python benchmarks/bench_report.py [--run DIR] [--opens 7]
     (without --run, a 10-iteration offline giraffe run is made first, about a minute)
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from idfra.report import write_report

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
ITERATIONS = 10


def make_run(out: Path) -> None:
    env = {k: v for k, v in os.environ.items() if not k.startswith("OPENAI_")}
    subprocess.run(
        [sys.executable, "-m", "idfra", "run", "giraffe", "--blocks", "giraffe", "--agent",
         "offline", "--iterations", str(ITERATIONS), "--out", str(out)],
        check=True, env=env, timeout=1800,
    )  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--run", type=Path, help="an existing run directory")
    parser.add_argument("--opens", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        run = args.run or Path(scratch) / "run"
        if args.run is None:
            start = time.perf_counter()
            make_run(run)
            print(
                f"made a {ITERATIONS}-iteration offline run in {time.perf_counter() - start:.1f} s"
            )
        out = Path(scratch) / "report.html"
        start = time.perf_counter()
        write_report(run, out)
        written = time.perf_counter() - start
        print(f"report written in {written:.2f} s, {out.stat().st_size / 1e6:.1f} MB")

        from playwright.sync_api import sync_playwright

        loads, walls = [], []
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            for _ in range(args.opens):
                page = browser.new_context().new_page()
                start = time.perf_counter()
                page.goto(out.as_uri(), wait_until="load")
                walls.append(time.perf_counter() - start)
                loads.append(
                    page.evaluate(
                        "() => performance.getEntriesByType('navigation')[0].loadEventEnd / 1000"
                    )
                )
                page.context.close()
            browser.close()
    print(
        f"load event (navigation start to load end), {args.opens} opens: "
        f"median {statistics.median(loads):.3f} s, max {max(loads):.3f} s; "
        f"goto wall median {statistics.median(walls):.3f} s"
    )


if __name__ == "__main__":
    main()
