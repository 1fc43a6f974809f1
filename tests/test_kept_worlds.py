"""A closed stability world is emptied of its blocks and kept, with its ground and collision
shapes, for the next world of the same parameters; a plan then settles bit for bit as in a
fresh client."""

from dataclasses import replace

import pytest

from idfra import kept_worlds
from idfra.blocks import Shape
from idfra.bullet import BulletClient, pybullet
from idfra.config import KEPT_SHAPES, PHYSICS, POOLED_CLIENTS
from idfra.physics import StabilityWorld, check_stability
from idfra.plan import AssemblyPlan
from tests.plans import cuboid, cylinder, plan

CUBE = (25, 25, 25)
STANDS = plan(cuboid(0, 0, 12.5, CUBE), cuboid(3, 0, 37.5, CUBE), cuboid(50, 0, 12.5, CUBE))
FALLS = plan(cuboid(0, 0, 25, (25, 25, 50)), cuboid(17, 0, 62.5, CUBE))
MIXED = plan(cuboid(0, 0, 10, (30, 20, 20)), cylinder(4, 0, 40, 10, 40), cuboid(60, 0, 12.5, CUBE))


def _poses(blocks: AssemblyPlan, steps: int = 60, params=PHYSICS):
    with StabilityWorld(params) as world:
        for block in blocks.blocks:
            world.add(block)
        world._step(steps)
        return [world.client.getBasePositionAndOrientation(b) for b in world.bodies]


def test_a_plan_settles_bit_for_bit_as_in_a_fresh_client_whatever_came_before():
    fresh = {}
    for name, blocks in (("stands", STANDS), ("falls", FALLS), ("mixed", MIXED)):
        kept_worlds.release_all()
        fresh[name] = _poses(blocks)
    kept_worlds.release_all()
    other = replace(PHYSICS, dt=1.0 / 240.0, lateral_friction=0.9)
    for name, blocks in (("falls", FALLS), ("mixed", MIXED), ("stands", STANDS)) * 2:
        _poses(MIXED, 20, other)  # a world of other parameters in between
        assert check_stability(FALLS).stable is False
        assert _poses(blocks) == fresh[name]


def test_a_closed_world_keeps_only_its_ground_and_the_shapes_of_its_blocks():
    kept_worlds.release_all()
    with StabilityWorld() as world:
        for block in STANDS.blocks:
            world.add(block)
        client, ground = world.client, world.ground
        assert client.getNumBodies() == 4
    assert client.getNumBodies() == 1 and client.getBodyUniqueId(0) == ground
    with StabilityWorld() as again:  # the same client, ground and cube shape
        assert again.client is client and again.ground == ground
        for block in STANDS.blocks:
            again.add(block)
        assert client.getNumBodies() == 4
        # two shapes so far, the ground's and the cube's: the next one made is the third
        assert client.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.01) == 2
        again.client.setTimeStep(0.01)  # whatever a user of the world changed
    # a shape per size, never another size's
    with StabilityWorld() as world:
        assert world.client.getPhysicsEngineParameters()["fixedTimeStep"] == PHYSICS.dt
        for block in (*FALLS.blocks, *MIXED.blocks):
            world.add(block)
        dimensions = [
            tuple(round(d, 9) for d in world.client.getCollisionShapeData(b, -1)[0][3])
            for b in world.bodies
        ]
        assert dimensions == [
            (0.025, 0.025, 0.05),
            (0.025, 0.025, 0.025),
            (0.03, 0.02, 0.02),
            (0.04, 0.01, 0.0),  # a cylinder: height, radius
            (0.025, 0.025, 0.025),
        ]
    assert client.getDynamicsInfo(ground, -1)[1] == PHYSICS.lateral_friction
    # a world of other parameters gets a client and a ground of its own; both are kept
    slippery = replace(PHYSICS, lateral_friction=0.9)
    with StabilityWorld(slippery) as other:
        assert other.client is not client and other.client.getNumBodies() == 1
        assert other.client.getDynamicsInfo(other.ground, -1)[1] == 0.9
        slippery_client = other.client
    with StabilityWorld() as world:
        assert world.client is client and world.ground == ground
    with StabilityWorld(slippery) as other:
        assert other.client is slippery_client


def test_a_visual_world_or_one_of_many_sizes_is_reset_and_the_idle_ones_are_bounded():
    kept_worlds.release_all()
    with StabilityWorld(visual=True) as world:
        world.add(STANDS.blocks[0])
        client = world.client
    assert client.getNumBodies() == 0
    assert client.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.01) == 0  # reset
    client.resetSimulation()
    with StabilityWorld() as world:  # an empty idle client serves before a new one
        assert world.client is client
    kept_worlds.release_all()
    sizes = plan(*(cuboid(40 * k, 0, 12.5, (20 + 0.1 * k, 25, 25)) for k in range(KEPT_SHAPES + 1)))
    with StabilityWorld() as world:
        for block in sizes.blocks:
            world.add(block)
        client = world.client
    assert client.getNumBodies() == 0
    worlds = [StabilityWorld() for _ in range(POOLED_CLIENTS + 2)]
    clients = [w.client for w in worlds]
    for w in worlds:
        w.close()
    assert sum(c.id >= 0 for c in clients) == POOLED_CLIENTS
    kept_worlds.release_all()
    assert all(c.id < 0 for c in clients)
    # one kind too many: the world idle longest is reset for it
    kinds = [replace(PHYSICS, lateral_friction=0.3 + 0.1 * k) for k in range(POOLED_CLIENTS + 1)]
    used = []
    for params in kinds:
        with StabilityWorld(params) as world:
            used.append(world.client)
    assert used[-1] is used[0] and len({id(c) for c in used}) == POOLED_CLIENTS
    assert used[0].getNumBodies() == 1
    assert used[0].getDynamicsInfo(0, -1)[1] == kinds[-1].lateral_friction


def test_a_thread_that_ends_disconnects_the_worlds_it_kept():
    # a Blox-Net task's candidates check plans in threads of their own, one pool per thread
    import threading

    kept: list[int] = []

    def candidate() -> None:
        assert check_stability(STANDS).stable
        with StabilityWorld(replace(PHYSICS, lateral_friction=0.9)) as world:
            world.add(STANDS.blocks[0])
        kept.extend(w.client.id for w in kept_worlds._IDLE.worlds)

    for _ in range(3):
        thread = threading.Thread(target=candidate)
        thread.start()
        thread.join(timeout=30)
    assert len(kept) == 6  # two kinds of world kept by each thread
    assert not any(pybullet.isConnected(physicsClientId=c) for c in kept)


def test_a_visual_world_takes_a_client_of_its_own_never_a_kept_ground():
    kept_worlds.release_all()
    with StabilityWorld() as world:
        kept = world.client
    with StabilityWorld(visual=True) as visual:
        assert visual.client is not kept  # the kept world's ground has no table colour
        assert visual.client.getNumBodies() == 1 and visual.ground == 0
        assert len(visual.client.getVisualShapeData(visual.ground)) == 1
    assert kept.getNumBodies() == 1  # still kept, with its ground
    with StabilityWorld() as world:
        assert world.client is kept


def test_a_world_of_as_many_sizes_as_are_kept_is_kept():
    kept_worlds.release_all()
    sizes = plan(*(cuboid(40 * k, 0, 12.5, (20 + 0.1 * k, 25, 25)) for k in range(KEPT_SHAPES)))
    with StabilityWorld() as world:
        for block in sizes.blocks:
            world.add(block)
        client = world.client
    assert client.getNumBodies() == 1  # its ground: the blocks' shapes are kept with it
    with StabilityWorld() as world:
        assert world.client is client and len(world._kept.shapes) == KEPT_SHAPES


def test_past_the_bound_the_world_idle_longest_is_disconnected():
    kept_worlds.release_all()
    worlds = [StabilityWorld() for _ in range(POOLED_CLIENTS + 2)]
    clients = [w.client for w in worlds]
    for w in worlds:
        w.close()
    assert [c.id >= 0 for c in clients] == [False, False] + [True] * POOLED_CLIENTS
    assert [w.client for w in kept_worlds._IDLE.worlds] == clients[2:]
    kept_worlds.release_all()


def test_only_a_kept_world_keeps_shapes():
    world = kept_worlds.KeptWorld(BulletClient())
    try:
        with pytest.raises(AssertionError, match=r"^only a kept world keeps shapes$"):
            world.collision_shape(Shape.CUBOID, (0.025, 0.025, 0.025))
        with pytest.raises(AssertionError, match=r"^only a kept world keeps shapes$"):
            world.keep_shape(Shape.CUBOID, (0.025, 0.025, 0.025), 1)
    finally:
        world.client.disconnect()
