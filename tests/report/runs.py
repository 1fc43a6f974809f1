"""Real run directories for the report tests (a plugin of the root conftest), through the CLI:
an offline IDfRA run, an LLM run against the scripted server, a Blox-Net run, and an
experiment directory built from them plus results files in the documented format.

The three runs are made once per session, shared by every xdist worker (`shared_dir`), each
with its own lessons database; tests only read them. The experiment directory, which the
report tests write ``report.html`` files into, is made by each worker from copies of them."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from tests import cli_runner
from tests.evaluation.helpers import write_png
from tests.fake_openai_server import FakeOpenAIServer, by_temperature
from tests.pipeline.test_run_llm import giraffe_blocks
from tests.shared_runs import RUN_TIMEOUT_S, shared_dir

SHAPE_SCORE = 0.73  # the scripted Judge's extra key, which the report must show
LLM_FEEDBACK = json.dumps(
    {
        "unavailable_blocks": "none",
        "missing_block_impact": "the horn stub does not exist in the set",
        "resemblance": "a four-legged animal with a long neck",
        "suggestions": ["add a head on the neck"],
        "shape_score": SHAPE_SCORE,
    }
)


OFFLINE_STDERR = "run-stderr.txt"  # beside the offline run: what `idfra run` printed


def idfra(
    *args: str, env: dict[str, str] | None = None, cwd: Path | None = None
) -> subprocess.CompletedProcess[str]:
    done = cli_runner.idfra(*args, env=env, timeout=RUN_TIMEOUT_S, cwd=cwd)
    assert done.returncode in (0, 1), done.stderr
    return done


@pytest.fixture(scope="session")
def offline_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One iteration with its build GIF (the LLM run has two, without GIFs), run as a user
    does: from the folder that holds it, with relative paths. What it printed is kept in
    ``OFFLINE_STDERR`` beside it."""

    def make(cwd: Path) -> None:
        done = idfra("run", "giraffe", "--blocks", "giraffe", "--agent", "offline",
                     "--iterations", "1", "--out", "run", "--lessons", "./lessons.sqlite",
                     cwd=cwd)  # fmt: skip
        (cwd / OFFLINE_STDERR).write_text(done.stderr)

    return shared_dir(tmp_path_factory, "offline", make) / "run"


@pytest.fixture(scope="session")
def llm_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two iterations; the replanned one asks for a block the set does not have."""
    with_missing = json.dumps(giraffe_blocks(with_z=True, extra_cube=True))

    def make(folder: Path) -> None:
        with FakeOpenAIServer() as server:
            server.default = by_temperature(
                {
                    0.5: json.dumps(giraffe_blocks(with_z=False)),
                    0.25: with_missing,  # the Replanner's Position stage
                    0.4: LLM_FEEDBACK,
                    0.0: '{"winner": "A"}',
                }
            )
            idfra("run", "giraffe", "--blocks", "giraffe", "--iterations", "2", "--no-gif",
                  "--out", str(folder / "run"), "--base-url", server.url,
                  env={"OPENAI_API_KEY": "sk-test-report",
                       "IDFRA_LESSONS": str(folder / "lessons.sqlite")})  # fmt: skip

    return shared_dir(tmp_path_factory, "llm", make) / "run"


@pytest.fixture(scope="session")
def bloxnet_run(tmp_path_factory: pytest.TempPathFactory) -> Path:

    def make(folder: Path) -> None:
        idfra("bloxnet", "giraffe", "--blocks", "giraffe", "--agent", "offline",
              "--candidates", "3", "--out", str(folder / "run"),
              env={"IDFRA_LESSONS": str(folder / "lessons.sqlite")})  # fmt: skip

    return shared_dir(tmp_path_factory, "bloxnet", make) / "run"


# Clearly test-only numbers: the page must show what the files say, whatever it is.
TABLE1_MD = """# Table I: VLM recognisability

| Method | N | Top-1 (%) | Mean rank | Relative rank | failed |
|---|---|---|---|---|---|
| IDfRA | 5 | 11.1 | 2.22 | 0.444 | 0 |
| Blox-Net | 5 | 33.3 | 3.33 | 0.666 | 1 |

Test fixture values, not measured.
"""
TABLE2_CSV = "method,target,blocks_correct_pct,success_pct,trials\nidfra,giraffe,97.5,90.0,4\n"
TABLE2_MD = """# Table II: physical feasibility (robot builds in simulation)

| Method | Assembly Design | % Blocks Correctly Placed | % Assemblies Successful | trials |
|---|---|---|---|---|
| idfra | giraffe | 97.50 | 90.00 | 4 |
| idfra | **mean** | 97.50 | 90.00 | 4 |
"""
# the fitted renders of the selected designs (results/renders/METHOD/TARGET/RUN.png)
RENDER_COLOURS = {"idfra": (200, 40, 40), "bloxnet": (40, 40, 200)}


def plot_fixture_fig5(path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], [0.0, 0.25], "--", label="mean (test fixture values)")
    ax.legend()
    fig.savefig(path, dpi=60)
    plt.close(fig)


@pytest.fixture(scope="session")
def experiment_dir(
    tmp_path_factory: pytest.TempPathFactory, offline_run: Path, bloxnet_run: Path
) -> Path:
    root = tmp_path_factory.mktemp("experiment") / "exp"
    idfra_dir = root / "runs" / "idfra" / "giraffe" / "0"
    bloxnet_dir = root / "runs" / "bloxnet" / "giraffe" / "0"
    shutil.copytree(offline_run, idfra_dir, ignore=shutil.ignore_patterns("report.html"))
    shutil.copytree(bloxnet_run, bloxnet_dir, ignore=shutil.ignore_patterns("report.html"))
    spec = {"name": "report-test", "targets": [{"target": "giraffe", "blocks": "giraffe"}],
            "methods": ["idfra", "bloxnet"], "runs": 2, "seed": 0, "agent": "offline",
            "model": "gpt-4o"}  # fmt: skip
    tasks = [
        {"method": "idfra", "target": "giraffe", "blocks": "giraffe", "run": 0, "seed": 11,
         "status": "completed", "seconds": 12.5, "worker": {"host": "test", "pid": 1},
         "cost_usd": 0.0, "run_dir": "runs/idfra/giraffe/0"},
        {"method": "bloxnet", "target": "giraffe", "blocks": "giraffe", "run": 0, "seed": 12,
         "status": "completed", "seconds": 3.5, "worker": {"host": "test", "pid": 2},
         "cost_usd": 0.0, "run_dir": "runs/bloxnet/giraffe/0"},
        {"method": "idfra", "target": "giraffe", "blocks": "giraffe", "run": 1, "seed": 13,
         "status": "failed", "seconds": 0.5, "worker": {"host": "test", "pid": 3},
         "cost_usd": 0.0, "run_dir": "runs/idfra/giraffe/1",
         "error": "test fixture: a failed task"},
    ]  # fmt: skip
    (root / "experiment.json").write_text(json.dumps({"spec": spec, "tasks": tasks}))
    results = root / "results"
    results.mkdir()
    (results / "table1.md").write_text(TABLE1_MD)
    (results / "table2.csv").write_text(TABLE2_CSV)
    (results / "table2.md").write_text(TABLE2_MD)
    renders = []
    for method, colour in RENDER_COLOURS.items():
        image = f"results/renders/{method}/giraffe/0.png"
        write_png(root / image, colour)
        renders.append({"method": method, "target": "giraffe", "run": 0, "image": image,
                        "fill": 0.8})  # fmt: skip
    (results / "evaluation.json").write_text(
        json.dumps({"evaluator_model": None, "designer_model": None, "renders": renders})
    )
    plot_fixture_fig5(results / "fig5.png")
    summary = {
        "spec": spec,
        "tasks": {"total": 3, "completed": 2, "failed": 1},
        "table1": [],
        "table2": [],
        "fig5": {"iterations": [0, 1], "mean": [0.0, 0.25], "std": [0.0, 0.125]},
        "cost_usd": {"idfra": 0.0, "bloxnet": 0.0},
    }
    (results / "summary.json").write_text(json.dumps(summary))
    return root
