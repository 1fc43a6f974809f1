"""Run a URScript program on the simulated UR5e and cup, and see where every block ends up.

The world is the one the program was recorded in: the same block set, the same spawn
layout (seed or measured layout). Each statement of the program's function is executed:

- ``set_tcp``: must be the suction tip's offset (the simulated tool);
- consecutive ``movej``: tracked as one joint path through their waypoints (the blend
  radii are not modelled: the simulated arm passes through each waypoint);
- ``movel``: a straight line of the tip at the given speed;
- ``guarded_movel``: the same line, stopped by the first touch, of the cup (nothing held)
  or of the held block on a support, as a real tool's contact detection would; the
  program must define ``guarded_movel`` (with ``tool_contact``) for a call to count;
- ``set_tool_digital_out`` on the vacuum output: the cup grips what it touches, or lets go;
- ``sleep``: the world steps on.

Then the world settles and each block's pose is compared with the plan, as a build is.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TypedDict, Unpack

import numpy as np
from scipy.spatial.transform import Rotation

from idfra.blocks import BlockSet
from idfra.config import PLACE_TOL_MM, PLACE_TOL_RAD, SUCTION_TOOL_LENGTH_M
from idfra.errors import SimulationError
from idfra.export.script_parser import (
    Assign,
    Block,
    Call,
    Expr,
    Name,
    Pose,
    Script,
    ScriptError,
    parse_script,
)
from idfra.export.urscript import GUARDED_MOVE
from idfra.plan import AssemblyPlan
from idfra.sim import kinematics
from idfra.sim.executor import Build, BuildOptions
from idfra.sim.layout import SpawnPose
from idfra.sim.symmetry import orientation_error
from idfra.sim.tasks import tasks_from_plan
from idfra.sim.world import pose_matrix

MAX_REPLAY_STATEMENTS = 100_000  # every statement moves or waits a bounded time
MAX_SLEEP_S = 10.0  # a longer sleep in a build program is refused


@dataclass(frozen=True)
class BlockReplay:
    """Where one block ended up after the program ran, against its planned pose."""

    index: int
    name: str
    instance: str
    error_mm: float
    orientation_error_rad: float
    ok: bool


@dataclass
class ReplayResult:
    blocks: list[BlockReplay]
    moves: dict[str, int]  # statements executed by kind
    problems: list[str] = field(default_factory=list)  # motions that failed, by line

    @property
    def success(self) -> bool:
        return bool(self.blocks) and all(b.ok for b in self.blocks)

    def to_json(self) -> dict[str, Any]:
        return {
            "success": self.success,
            "tolerance_mm": PLACE_TOL_MM,
            "tolerance_rad": PLACE_TOL_RAD,
            "blocks": [asdict(b) for b in self.blocks],
            "moves": dict(self.moves),
            "problems": list(self.problems),
        }

    def lines(self) -> list[str]:
        """A line per block, the failed motions, and the verdict."""
        out = [
            f"block {b.index} {b.instance}{f' {b.name!r}' if b.name else ''}: {b.error_mm:.2f} mm, "
            f"{b.orientation_error_rad:.4f} rad {'ok' if b.ok else 'OFF'}"
            for b in self.blocks
        ]
        out += [f"problem: {p}" for p in self.problems]
        good = sum(b.ok for b in self.blocks)
        verdict = "verified" if self.success else "NOT verified"
        out.append(
            f"{verdict}: {good} of {len(self.blocks)} blocks within {PLACE_TOL_MM:g} mm and "
            f"{PLACE_TOL_RAD:g} rad of the plan"
        )
        return out


def _number(expr: Expr | None, call: Call, what: str) -> float:
    if isinstance(expr, bool) or not isinstance(expr, float):
        raise ScriptError(f"line {call.line}: {call.name}: {what} must be a number")
    return expr


def _pose(expr: Expr, call: Call) -> np.ndarray:
    if not isinstance(expr, Pose):
        raise ScriptError(f"line {call.line}: {call.name}: the target must be a pose p[...]")
    x, y, z, rx, ry, rz = expr.values
    return pose_matrix([x, y, z], Rotation.from_rotvec([rx, ry, rz]).as_matrix())


def _joints(expr: Expr, call: Call) -> np.ndarray:
    if not isinstance(expr, list) or len(expr) != 6:
        raise ScriptError(f"line {call.line}: movej: the target must be six joint angles")
    return np.array([_number(v, call, "a joint angle") for v in expr])


def _check_guarded_definition(script: Script) -> None:
    """A ``guarded_movel`` call means a move stopped by contact only if the program says so."""
    function = script.definitions("def").get(GUARDED_MOVE)
    if function is None or function.params[:1] != ("target",):
        raise ScriptError(f"the program calls {GUARDED_MOVE} but does not define it")
    calls = _calls(function.body)
    threads = script.definitions("thread")
    moves = [c for t in threads.values() for c in _calls(t.body) if c.name == "movel"]
    if "tool_contact" not in {c.name for c in calls} or not moves:
        raise ScriptError(f"{GUARDED_MOVE} does not stop a movel on tool_contact")


def _calls(body: Sequence[object]) -> list[Call]:
    found: list[Call] = []

    def walk(expr: object) -> None:
        if isinstance(expr, Call):
            found.append(expr)
            for arg in (*expr.args, *(v for _, v in expr.kwargs)):
                walk(arg)
        elif isinstance(expr, list):
            for item in expr:
                walk(item)
        elif hasattr(expr, "__dataclass_fields__"):
            for name in expr.__dataclass_fields__:
                walk(getattr(expr, name))

    for statement in body:
        if isinstance(statement, Block):
            if statement.condition is not None:
                walk(statement.condition)
            found.extend(_calls(list(statement.body)))
        else:
            walk(statement)
    return found


class _Replayer:
    def __init__(self, build: Build, suction_output: int) -> None:
        self.build = build
        self.arm = build.arm
        self.robot = build.arm.robot
        self.suction = build.arm.suction
        self.world = build.world
        self.output = suction_output
        self.pending: list[np.ndarray] = []
        self.moves: dict[str, int] = {}
        self.problems: list[str] = []

    def flush(self) -> None:
        """Track the movej waypoints gathered so far as one path."""
        if not self.pending:
            return
        joints = np.array(self.pending)
        self.pending = []
        outcome = self.robot.follow(joints, kinematics.forward_tip(joints[-1]))
        if not outcome.status.ok:
            self.problems.append(f"movej path: {outcome.status.value} {outcome.detail}".strip())

    def line(self, call: Call, *, guarded: bool) -> None:
        if not call.args:
            raise ScriptError(f"line {call.line}: {call.name}: no target pose")
        target = _pose(call.args[0], call)
        speed = _number(call.keyword("v"), call, "v")
        if speed <= 0:
            raise ScriptError(f"line {call.line}: {call.name}: v must be positive")
        held = self.suction.held
        stop = None
        if guarded:
            if held is None:

                def stop() -> bool:
                    return self.suction.touching() is not None
            else:

                def stop() -> bool:
                    return self.arm.support_touch(held)

        outcome = self.robot.move_line(target, speed=speed, stop=stop)
        if not outcome.status.ok:
            self.problems.append(f"line {call.line}: {call.name}: {outcome.status.value}")

    def execute(self, call: Call) -> None:
        name = call.name
        self.moves[name] = self.moves.get(name, 0) + 1
        if name == "movej":
            if not call.args:
                raise ScriptError(f"line {call.line}: movej: no target")
            self.pending.append(_joints(call.args[0], call))
            return
        self.flush()
        if name == "movel":
            self.line(call, guarded=False)
        elif name == GUARDED_MOVE:
            self.line(call, guarded=True)
        elif name == "set_tool_digital_out":
            if len(call.args) != 2 or not isinstance(call.args[1], bool):
                raise ScriptError(f"line {call.line}: set_tool_digital_out(n, True|False)")
            if _number(call.args[0], call, "the output") != self.output:
                return  # another output than the vacuum's
            if call.args[1]:
                if self.suction.activate() is None:
                    self.problems.append(f"line {call.line}: the cup gripped nothing")
            else:
                self.suction.release()
        elif name == "sleep":
            seconds = _number(call.args[0] if call.args else None, call, "the time")
            if not 0 <= seconds <= MAX_SLEEP_S:
                raise ScriptError(f"line {call.line}: sleep({seconds:g}) is not 0..{MAX_SLEEP_S:g}")
            self.world.step(round(seconds / self.world.params.dt))
        elif name == "set_tcp":
            tcp = call.args[0] if call.args else None
            expected = (0.0, 0.0, SUCTION_TOOL_LENGTH_M, 0.0, 0.0, 0.0)
            if not isinstance(tcp, Pose) or not np.allclose(tcp.values, expected, atol=1e-4):
                raise ScriptError(
                    f"line {call.line}: set_tcp must be the suction tip p{list(expected)}"
                )
        else:
            raise ScriptError(f"line {call.line}: {name}() is not a motion the replay knows")


def replay_script(
    script: Script,
    plan: AssemblyPlan,
    blockset: BlockSet,
    *,
    seed: int = 0,
    layout: dict[str, SpawnPose] | None = None,
    suction_output: int = 0,
) -> ReplayResult:
    """Run ``script`` in a fresh world with the plan's blocks spawned as when it was written.

    Raises:
        ScriptError: a statement outside the subset the replay executes (naming its line).
        SimulationError: the plan needs blocks the set lacks.
    """
    tasks, missing = tasks_from_plan(plan, blockset)
    if missing:
        raise SimulationError(f"the plan needs blocks the set lacks: {', '.join(missing)}")
    statements = script.main.body
    if len(statements) > MAX_REPLAY_STATEMENTS:
        raise ScriptError(f"{len(statements)} statements: more than {MAX_REPLAY_STATEMENTS}")
    calls = [s for s in statements if isinstance(s, Call)]
    if any(c.name == GUARDED_MOVE for c in calls):
        _check_guarded_definition(script)
    build = Build(tasks, seed, options=BuildOptions(layout=layout))
    try:
        runner = _Replayer(build, suction_output)
        for statement in statements:
            if isinstance(statement, Call):
                runner.execute(statement)
            elif isinstance(statement, Block) or _is_setup(statement):
                continue  # definitions and the guard's globals: used through the calls
            else:
                raise ScriptError(f"line {statement.line}: not a statement the replay runs")
        runner.flush()
        build.arm.drop_held()  # a program that ends holding a block lets go of it
        build.world.settle()
        blocks = []
        for task in tasks:
            if task.spec is None or task.target is None or task.instance is None:
                continue
            pose = build.world.pose(build.bodies[task.index])
            error_mm = float(np.linalg.norm(pose[:3, 3] - task.target[:3, 3])) * 1000.0
            angle = float(orientation_error(task.spec, pose[:3, :3], task.target[:3, :3]))
            blocks.append(
                BlockReplay(
                    task.index,
                    task.name,
                    task.instance,
                    round(error_mm, 3),
                    round(angle, 4),
                    error_mm <= PLACE_TOL_MM and angle <= PLACE_TOL_RAD,
                )
            )
        return ReplayResult(blocks, runner.moves, runner.problems)
    finally:
        build.close()


def _is_setup(statement: object) -> bool:
    """A global of the guard's (``global guard_... = ...``): it moves nothing."""
    return (
        isinstance(statement, Assign)
        and statement.is_global
        and isinstance(statement.value, float | bool | Pose | Name)
    )


class ReplayOptions(TypedDict, total=False):
    """`replay_script`'s keyword arguments: the spawn seed or layout, the cup's output."""

    seed: int
    layout: dict[str, SpawnPose] | None
    suction_output: int


def verify_script(
    path: Path, plan: AssemblyPlan, blockset: BlockSet, **options: Unpack[ReplayOptions]
) -> ReplayResult:
    """Read the URScript file ``path``, parse it and replay it (see `replay_script`, which
    takes the same ``options``).

    Raises:
        InputError: unreadable or not UTF-8; `ScriptError` naming the file and line.
    """
    from idfra.jsonfile import decode_text

    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise ScriptError(f"{path}: cannot read ({exc.strerror or exc})") from None
    text = decode_text(data, source=str(path), error=ScriptError)
    try:
        script = parse_script(text)
    except ScriptError as exc:
        raise ScriptError(f"{path}: {exc}") from None
    return replay_script(script, plan, blockset, **options)
