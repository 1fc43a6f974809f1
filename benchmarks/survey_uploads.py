"""The survey server's peak memory under concurrent large uploads.

Starts ``idfra survey serve`` in its own process, streams N bodies of SIZE MiB at
``/api/votes`` at once (half with a Content-Length, half chunked), and prints the server's
peak resident set (VmHWM) before and after, and what each upload got back.

Run: .venv/bin/python benchmarks/survey_uploads.py [--uploads 6] [--mib 100]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.survey.helpers import ServerProcess, write_pairs
from tests.survey.uploads import concurrent_uploads, peak_rss_mib


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--uploads", type=int, default=6)
    parser.add_argument("--mib", type=int, default=100)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        pairs = write_pairs(Path(scratch) / "survey")
        server = ServerProcess(pairs, Path(scratch) / "votes.sqlite")
        try:
            time.sleep(0.5)
            before = peak_rss_mib(server.proc.pid)
            began = time.monotonic()
            uploads = concurrent_uploads(server.port, "/api/votes", args.mib << 20, args.uploads)
            took = time.monotonic() - began
            after = peak_rss_mib(server.proc.pid)
        finally:
            server.kill()
    print(f"{args.uploads} concurrent uploads of {args.mib} MiB in {took:.1f} s")
    print(f"server peak RSS (VmHWM): {before:.1f} MiB before, {after:.1f} MiB after "
          f"(+{after - before:.1f} MiB)")  # fmt: skip
    for n, upload in enumerate(uploads):
        framing = "chunked" if n % 2 else "Content-Length"
        error = f", {upload.errors[0]}" if upload.errors else ""
        print(f"  upload {n} ({framing}): status {upload.status}, "
              f"{upload.sent / 2**20:.0f} MiB sent{error}")  # fmt: skip


if __name__ == "__main__":
    main()
