"""Programs for a real UR5e: URScript, and the same waypoints as JSON for a ROS driver."""

from idfra.export.program import BuildProgram, ProgramStep, program_from_log
from idfra.export.urscript import program_json, urscript

__all__ = ["BuildProgram", "ProgramStep", "program_from_log", "program_json", "urscript"]
