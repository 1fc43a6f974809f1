"""One body factory for every world: a block's collision (and visual) shape, mass, friction.

The stability check and the robot world build blocks here, so both simulate the same
bodies: the paper's density and frictions (DESIGN §4), the calibrated contact surface
(``sim.contact``), anchored friction, and sleeping only below ``PhysicsParams.sleep_speed``
(far below any topple that is still going on).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from idfra.blocks import Shape, volume_m3
from idfra.bullet import BulletClient, pybullet
from idfra.config import PhysicsParams
from idfra.sim.contact import configure_surface


def create_block_body(
    client: BulletClient,
    shape: Shape,
    extents_m: tuple[float, float, float],
    position: Sequence[float],
    orientation: Sequence[float],
    params: PhysicsParams,
    rgba: Sequence[float] | None = None,
) -> int:
    """A block body at a pose (m, xyzw quaternion); with a visual shape when ``rgba`` is given.

    Args:
        extents_m: the block's own x, y, z extents (a cylinder's x is its diameter).
    """
    ex, ey, ez = extents_m
    collision: dict[str, Any]
    visual: dict[str, Any]
    if shape is Shape.CYLINDER:
        kind = pybullet.GEOM_CYLINDER
        collision = {"radius": ex / 2.0, "height": ez}
        visual = {"radius": ex / 2.0, "length": ez}
    else:
        kind = pybullet.GEOM_BOX
        collision = visual = {"halfExtents": [ex / 2.0, ey / 2.0, ez / 2.0]}
    collision_id = client.createCollisionShape(kind, **collision)
    visual_id = -1
    if rgba is not None:
        visual_id = client.createVisualShape(kind, rgbaColor=list(rgba), **visual)
    mass = params.density_kg_m3 * volume_m3(shape, (ex, ey, ez))
    body: int = client.createMultiBody(
        mass, collision_id, visual_id, list(position), list(orientation)
    )
    client.changeDynamics(
        body,
        -1,
        lateralFriction=params.lateral_friction,
        spinningFriction=params.spinning_friction,
        # anchored friction: without it a block pressed between two others (a post under a
        # slab) creeps about its vertical axis, ~0.02 rad/s, a solver artefact; Coulomb
        # limits (sliding, toppling) are unchanged
        frictionAnchor=1,
        # blocks at rest sleep (and cost nothing) until something touches them; the
        # threshold is low enough that a slow topple is never frozen
        activationState=pybullet.ACTIVATION_STATE_ENABLE_SLEEPING,
        sleepThreshold=params.sleep_speed,
    )
    configure_surface(client, body, params)
    return body
