"""Mutation testing (mutmut) of one module at a time, against that module's own tests.

Each module is mutated in its own scratch copy of the repository under
``.mutation/<module>/`` with a generated ``[tool.mutmut]`` section, so runs do not share
state and each mutant is tried only against the tests listed for its module. A mutant that
mypy --strict rejects (part of ``make test``) counts as killed without a test run. Prints one
line per module: killed, survived, other outcomes and the score; the survivors' names are in
``.mutation/<module>/survivors.txt`` (``mutmut show NAME`` there shows one).

A MODULE is a name of the table below, or any module or package of ``src/idfra`` written as a
path without ``.py`` (``sim/timing``, ``experiment/results``): a module ``a/b`` is tried against
``tests/a/test_b.py``, a package ``a/b`` (every module under it) against ``tests/a/b/``.

Usage: python scripts/mutation.py [MODULE ...] [--max-children N] [--time-limit S] [--no-mypy]
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRATCH = ROOT / ".mutation"
# module (as named on the command line) -> (files to mutate, its own tests)
MODULES: dict[str, tuple[list[str], list[str]]] = {
    "inventory": (["src/idfra/inventory.py"], ["tests/test_inventory.py"]),
    "geometry": (["src/idfra/geometry.py"], ["tests/test_geometry.py"]),
    "check": (
        ["src/idfra/check.py"],
        [
            "tests/test_check_parts.py",
            "tests/test_check.py",
            "tests/test_physics.py",
            "tests/test_proven.py",
            "tests/test_check_fast_path.py",
        ],
    ),
    "evaluation": (["src/idfra/evaluation/*.py"], ["tests/evaluation"]),
    "baseline": (["src/idfra/baseline/*.py"], ["tests/baseline", "tests/cli/test_baseline.py"]),
    "statics": (
        ["src/idfra/statics.py"],
        ["tests/test_statics.py", "tests/test_statics_contacts.py"],
    ),
    "experiment/runner": (
        ["src/idfra/experiment/runner.py"],
        [
            "tests/experiment/test_runner.py",
            "tests/experiment/test_runner_resume.py",
            "tests/experiment/test_backends.py",
        ],
    ),
    "experiment/tasks": (
        ["src/idfra/experiment/tasks.py"],
        [
            "tests/experiment/test_task_outcomes.py",
            "tests/experiment/test_tasks.py",
            "tests/experiment/test_backends.py",
        ],
    ),
    "experiment/results/fig5": (
        ["src/idfra/experiment/results/fig5.py"],
        ["tests/experiment/results/test_fig5.py", "tests/experiment/results/test_fig5_vlm.py"],
    ),
    # survey/results (the Fig. 4 figures and chart) is its own entry: its tests draw charts
    "survey": (
        [
            f"src/idfra/survey/{name}.py"
            for name in [
                "__init__",
                "app",
                "body",
                "bodycap",
                "database",
                "headers",
                "limits",
                "order",
                "pairs",
                "server",
                "settings",
                "writer",
            ]
        ],
        ["tests/survey", "tests/cli/test_survey.py"],
    ),
    "survey/results": (["src/idfra/survey/results.py"], ["tests/survey/test_results.py"]),
    # the survey one part at a time, each against the in-process tests that exercise it (a
    # test that runs ``idfra`` in a child process runs unmutated code: it can kill nothing)
    "survey/database": (
        ["src/idfra/survey/database.py", "src/idfra/survey/writer.py"],
        ["tests/survey/test_database.py", "tests/survey/test_writer.py"],
    ),
    "survey/app": (
        ["src/idfra/survey/app.py"],
        [
            "tests/survey/test_app.py",
            "tests/survey/test_app_answers.py",
            "tests/survey/test_invites.py",
            "tests/survey/test_limits.py",
            # the middleware the app is made with: the allowed hosts first, then the body cap
            "tests/survey/test_headers.py::test_only_the_allowed_hosts_are_answered",
            "tests/survey/test_headers.py::test_another_host_is_refused_before_its_body_is_measured",
            "tests/survey/test_body_cap.py::test_a_declared_length_over_the_cap_is_413_before_any_body_is_sent",
        ],
    ),
    # headers.py only against the tests that drive its middleware directly: uvicorn probes
    # the outermost app by calling it with no arguments, which a mutated (wrapped) __call__
    # takes, so a server whose SecurityHeaders is mutated does not start
    "survey/headers": (["src/idfra/survey/headers.py"], ["tests/survey/test_asgi_parts.py"]),
    "survey/http": (
        [f"src/idfra/survey/{name}.py" for name in ("body", "bodycap", "limits")],
        [
            "tests/survey/test_body.py",
            "tests/survey/test_asgi_parts.py",
            "tests/survey/test_body_cap.py",
            "tests/survey/test_headers.py",
            "tests/survey/test_hostile_input.py",
            "tests/survey/test_limits.py",
        ],
    ),
    "survey/server": (
        ["src/idfra/survey/server.py"],
        ["tests/survey/test_serve.py", "tests/survey/test_app_answers.py"],
    ),
    "export": (["src/idfra/export/*.py"], ["tests/export", "tests/cli/test_export.py"]),
    # the program and its URScript against the tests that need no simulated build (the
    # others build in the simulator: seconds per mutant)
    "export/program": (
        ["src/idfra/export/program.py", "src/idfra/export/urscript.py"],
        [
            "tests/export/test_program_log.py",
            "tests/export/test_urscript_text.py",
            *(
                f"tests/export/test_urscript.py::test_{name}"
                for name in (
                    "a_speed_beyond_the_limits_is_refused",
                    "the_limits_themselves_are_accepted",
                    "a_pose_is_metres_and_a_rotation_vector_in_radians",
                    "the_guarded_limit_lies_the_overshoot_below_the_touch",
                    "blend_radii_shrink_beside_short_segments_and_end_at_0",
                    "only_a_straight_vertical_motion_counts_as_vertical",
                )
            ),
        ],
    ),
    # the stability measures, each against its own tests and the check tests that reach it
    # in-process (no simulated build)
    "margins": (
        ["src/idfra/margins.py"],
        [
            "tests/test_margins.py",
            *(
                f"tests/test_check.py::test_{name}"
                for name in (
                    "margins_are_reported_per_block_and_for_the_plan_when_asked",
                    "margins_can_be_added_to_a_check_afterwards",
                )
            ),
        ],
    ),
    "joints": (
        ["src/idfra/joints.py"],
        [
            "tests/test_joints.py",
            "tests/test_check.py::test_a_tower_past_its_lowest_joint_names_the_blocks_it_carries",
            "tests/test_check_fast_path.py::"
            "test_a_stack_that_tips_as_a_whole_is_judged_without_an_equilibrium_lp",
        ],
    ),
    "reach": (
        ["src/idfra/reach.py"],
        [
            "tests/test_reach.py",
            "tests/test_check_fast_path.py::"
            "test_a_falling_plan_finds_its_contacts_once_and_its_order_search_reuses_the_prefixes",
        ],
    ),
    # the stack proof against the check tests that need no full simulation (the verdicts'
    # comparison with the full checks settles each plan in PyBullet: seconds per mutant)
    "stack_proof": (
        ["src/idfra/stack_proof.py"],
        [
            "tests/test_stack_proof.py",
            "tests/test_proven.py",
            *(
                f"tests/test_check_fast_path.py::test_{name}"
                for name in (
                    "the_plans_straddle_the_brief_simulations_margin",
                    "the_lp_runs_only_on_the_prefixes_the_stack_proof_misses",
                    "a_falling_plan_finds_its_contacts_once_and_its_order_search_reuses_the_prefixes",
                    "a_stack_that_tips_as_a_whole_is_judged_without_an_equilibrium_lp",
                )
            ),
        ],
    ),
    "robustness": (
        ["src/idfra/robustness.py"],
        [
            "tests/test_robustness.py",
            *(
                f"tests/test_check.py::test_{name}"
                for name in (
                    "a_tower_past_its_lowest_joint_names_the_blocks_it_carries",
                    "margins_are_reported_per_block_and_for_the_plan_when_asked",
                    "margins_can_be_added_to_a_check_afterwards",
                )
            ),
        ],
    ),
    "lp": (["src/idfra/lp.py"], ["tests/test_lp.py", "tests/test_joints.py"]),
    # the bodies and contact model every world shares, against the tests that read a
    # world's bodies and solver settings (the robot world's too)
    "sim/bodies": (
        ["src/idfra/sim/bodies.py"],
        [
            "tests/test_physics.py",
            "tests/test_kept_worlds.py",
            "tests/test_stability_world.py",
            "tests/sim/test_world.py",
        ],
    ),
    "sim/contact": (
        ["src/idfra/sim/contact.py"],
        [
            "tests/test_physics.py",
            "tests/test_kept_worlds.py",
            "tests/test_stability_world.py",
            "tests/test_fall_finish.py",
            "tests/sim/test_world.py",
        ],
    ),
    # the settle loop and the stability world against the tests that settle small worlds
    # in-process (not the fast check's comparisons with the full checks: seconds per mutant)
    "sim/settle": (
        ["src/idfra/sim/settle.py"],
        [
            "tests/sim/test_settle_loop.py",
            "tests/sim/test_settle.py",
            "tests/test_fall_rest.py",
            "tests/test_fall_finish.py",
        ],
    ),
    "physics": (
        ["src/idfra/physics.py"],
        [
            "tests/test_stability_world.py",
            "tests/test_physics.py",
            "tests/test_fall_finish.py",
            "tests/test_fall_rest.py",
            "tests/test_kept_worlds.py",
            "tests/sim/test_settle.py",
        ],
    ),
    "sim/protective": (["src/idfra/sim/protective.py"], ["tests/sim/test_protective.py"]),
    "sim/clearpath": (["src/idfra/sim/clearpath.py"], ["tests/sim/test_clearpath.py"]),
    "export/script_parser": (
        ["src/idfra/export/script_parser.py"],
        ["tests/export/test_script_parser.py", "tests/export/test_script_parser_edges.py"],
    ),
    # the replay and the recorded build against one-block programs and builds (a mutant of
    # either needs a simulated build; the three-block replays of test_replay.py are slow)
    "export/replay": (
        ["src/idfra/export/replay.py"],
        ["tests/export/test_replay_statements.py", "tests/export/test_replay.py"],
    ),
    "export/build": (
        ["src/idfra/export/build.py"],
        ["tests/export/test_build.py", "tests/export/test_replay.py"],
    ),
    # the designs and the evaluation against the evaluation of a hand-made experiment
    "experiment/results/designs": (
        ["src/idfra/experiment/results/designs.py"],
        [
            "tests/experiment/results/test_designs.py",
            "tests/experiment/test_store.py",
            "tests/experiment/results/test_evaluate.py",
        ],
    ),
    "experiment/results/evaluate": (
        ["src/idfra/experiment/results/evaluate.py"],
        [
            "tests/experiment/results/test_evaluate_parts.py",
            "tests/experiment/results/test_evaluate.py",
            "tests/experiment/test_store.py",
            "tests/experiment/results/test_table1.py",
        ],
    ),
    "report": (["src/idfra/report/*.py"], ["tests/report", "tests/cli/test_report.py"]),
    # the request slots' priorities are tested beside the queue of waiters
    "experiment/limiter": (
        ["src/idfra/experiment/limiter.py"],
        ["tests/experiment/test_limiter.py", "tests/experiment/test_slot_queue.py"],
    ),
    "experiment/estimate": (
        ["src/idfra/experiment/estimate.py"],
        ["tests/experiment/test_estimate.py", "tests/experiment/test_runner.py"],
    ),
    "agents/llm/selector": (
        ["src/idfra/agents/llm/selector.py"],
        ["tests/agents/llm/test_selector.py", "tests/agents/llm/test_selector_details.py"],
    ),
}
COPIED = ("tests", "examples", "blocksets")  # besides src/: what the tests read
MUTMUT_SECTION = """
[tool.mutmut]
source_paths = ["src/idfra"]
also_copy = ["examples", "blocksets"]
only_mutate = {only}
pytest_add_cli_args_test_selection = {tests}
pytest_add_cli_args = ["-x", "-q", "-p", "no:cacheprovider", "-m", "not slow", "-n", "0"]
use_git_change_detection = false
track_dependencies = false
type_check_command = {type_check}
"""


def targets(module: str) -> tuple[list[str], list[str]] | None:
    """The files to mutate and the tests to run for ``module``; None where there is none."""
    if module in MODULES:
        return MODULES[module]
    name = module.strip("/").removesuffix(".py")
    source, parent, leaf = ROOT / "src" / "idfra" / name, Path(name).parent, Path(name).name
    if source.is_dir() and (source / "__init__.py").is_file():
        files, tests = [f"src/idfra/{name}/*.py"], [f"tests/{name}"]
    elif source.with_suffix(".py").is_file():
        files, tests = [f"src/idfra/{name}.py"], [str(Path("tests") / parent / f"test_{leaf}.py")]
    else:
        return None
    if not all((ROOT / t).exists() for t in tests):
        return None
    return files, tests


def _scratch_copy(module: str, mypy: bool) -> Path:
    found = targets(module)
    assert found is not None
    only, tests = found
    work = SCRATCH / module.strip("/").replace("/", "-")
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "src", work / "src", ignore=ignore)
    for folder in COPIED:
        shutil.copytree(ROOT / folder, work / folder, ignore=ignore)
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    # mypy --strict is part of `make test`: a mutant it rejects is killed without a test run
    # (mutmut marks its own lines ``type: ignore``, not all of which are needed)
    checked = sorted(str(p.relative_to(work)) for pattern in only for p in work.glob(pattern))
    type_check = (
        [sys.executable, "-m", "mypy", *checked, "--output", "json", "--no-warn-unused-ignores"]
        if mypy
        else []
    )
    section = MUTMUT_SECTION.format(
        only=json.dumps(only), tests=json.dumps(tests), type_check=json.dumps(type_check)
    )
    (work / "pyproject.toml").write_text(pyproject + section, encoding="utf-8")
    return work


def _outcomes(work: Path) -> dict[str, str]:
    """Each mutant's outcome (mutmut's names, spaces as ``_``), from its result files."""
    from mutmut.stats import status_by_exit_code

    outcomes: dict[str, str] = {}
    for meta in sorted((work / "mutants").rglob("*.py.meta")):
        codes = json.loads(meta.read_text(encoding="utf-8"))["exit_code_by_key"]
        for name, code in codes.items():
            outcomes[name] = status_by_exit_code[code].replace(" ", "_")
    return outcomes


def _counts(work: Path) -> dict[str, int]:
    """Mutants of each outcome; the survivors' names go to ``survivors.txt`` in ``work``."""
    outcomes = _outcomes(work)
    survivors = [name for name, status in outcomes.items() if status == "survived"]
    (work / "survivors.txt").write_text("".join(f"{n}\n" for n in survivors), encoding="utf-8")
    counts: dict[str, int] = {}
    for status in outcomes.values():
        counts[status] = counts.get(status, 0) + 1
    return counts


def run_module(module: str, max_children: int, time_limit_s: float, mypy: bool) -> dict[str, int]:
    work = _scratch_copy(module, mypy)
    started = time.monotonic()
    log = work / "mutmut.log"
    try:
        with log.open("wb") as out:
            done = subprocess.run(
                [sys.executable, "-m", "mutmut", "run", "--max-children", str(max_children)],
                cwd=work,
                check=False,
                timeout=time_limit_s,
                stdout=out,
                stderr=subprocess.STDOUT,
            )
        if done.returncode != 0:
            print(
                f"{module}: mutmut exited {done.returncode}; its output is in {log}",
                file=sys.stderr,
            )
    except subprocess.TimeoutExpired:
        print(f"{module}: stopped after {time_limit_s:g} s; counts are partial", file=sys.stderr)
    counts = _counts(work)
    counts["seconds"] = round(time.monotonic() - started)
    return counts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "modules", nargs="*", metavar="MODULE", help=f"some of: {', '.join(MODULES)} (all)"
    )
    parser.add_argument("--max-children", type=int, default=1)
    parser.add_argument("--time-limit", type=float, default=1800.0, help="seconds per module")
    parser.add_argument(
        "--no-mypy",
        dest="mypy",
        action="store_false",
        help="do not count the mutants mypy --strict rejects as killed before any test runs "
        "(one mypy run over the mutated files: minutes; it rejects about a fifth of them)",
    )
    args = parser.parse_args()
    unknown = [m for m in args.modules if targets(m) is None]
    if unknown:
        parser.error(
            f"unknown module {unknown[0]!r} (or it has no tests/ file of its own): one of "
            f"{', '.join(MODULES)}, or a module or package of src/idfra such as sim/timing"
        )
    for module in args.modules or list(MODULES):
        counts = run_module(module, args.max_children, args.time_limit, args.mypy)
        killed = sum(counts.get(k, 0) for k in ("killed", "timeout", "caught_by_type_check"))
        tried = killed + counts.get("survived", 0)
        score = 100.0 * killed / tried if tried else 0.0
        print(
            f"{module}: {killed} killed ({counts.get('caught_by_type_check', 0)} by mypy), "
            f"{counts.get('survived', 0)} survived, "
            f"{counts.get('no_tests', 0)} without tests, {counts.get('skipped', 0)} skipped; "
            f"score {score:.1f} % ({counts['seconds']} s)",
            flush=True,
        )


if __name__ == "__main__":
    main()
