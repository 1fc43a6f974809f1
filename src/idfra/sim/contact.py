"""The contact model every world shares, calibrated against rigid statics.

PyBullet's defaults round every edge and leave a stack's contact forces unconverged, so a
simulated tower tips before its centre of mass leaves the support (``PhysicsParams``
gives each setting and its physical reason). The stability check (``physics``), renders and
the robot world (``sim.world``: its table and blocks) apply it, so a plan the check finds
standing is built on the same contacts.
"""

from __future__ import annotations

from idfra.bullet import BulletClient
from idfra.config import PhysicsParams


def configure_solver(client: BulletClient, params: PhysicsParams) -> None:
    """Gravity, time step and the contact solver of a fresh world."""
    client.setGravity(0.0, 0.0, params.gravity)
    client.setTimeStep(params.dt)
    client.setPhysicsEngineParameter(
        numSolverIterations=params.solver_iterations,
        solverResidualThreshold=params.solver_residual_m_s,
    )


def configure_surface(
    client: BulletClient, body: int, params: PhysicsParams, *, shape_margin: bool = True
) -> None:
    """The contact surface of a block or the table: sharp edges, no bounce.

    Args:
        shape_margin: set the collision margin of the body's shape; False where the shape
            is shared with a body that set it already (a margin is the shape's, not the body's).
    """
    if shape_margin:
        client.changeDynamics(
            body,
            -1,
            collisionMargin=params.collision_margin_m,
            restitution=params.restitution,
        )
    else:
        client.changeDynamics(body, -1, restitution=params.restitution)
