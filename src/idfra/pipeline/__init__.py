"""The IDfRA loop and its run directory.

Loop            design → build → judge → replan, then select (``loop``)
RunConfig       what defines a run (``run_config``)
RunStore        the run directory's files, read back as models (``run_files``)
RobotBuilder    the simulated UR5e as the loop's builder (``robot_builder``)
"""

from idfra.pipeline.loop import (
    Builder,
    Loop,
    Progress,
    iteration_seed,
    resume_records,
    usage_of,
    usage_snapshot,
)
from idfra.pipeline.robot_builder import RobotBuilder
from idfra.pipeline.run_config import RunConfig
from idfra.pipeline.run_files import (
    COMPLETE_MARKER,
    EXECUTION_FILE,
    RunStore,
    RunSummary,
    load_build,
)

__all__ = [
    "COMPLETE_MARKER",
    "EXECUTION_FILE",
    "Builder",
    "Loop",
    "Progress",
    "RobotBuilder",
    "RunConfig",
    "RunStore",
    "RunSummary",
    "iteration_seed",
    "load_build",
    "resume_records",
    "usage_of",
    "usage_snapshot",
]
