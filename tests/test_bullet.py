"""PyBullet clients: each owns its world, and nothing reaches stdout."""

from __future__ import annotations

import subprocess
import sys

from idfra.bullet import BulletClient, pybullet


def test_two_clients_are_two_worlds() -> None:
    with BulletClient() as first, BulletClient() as second:
        assert first.id != second.id
        shape = first.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.1, 0.1, 0.1])
        first.createMultiBody(1.0, shape, -1, [0, 0, 1])
        assert first.getNumBodies() == 1
        assert second.getNumBodies() == 0


def test_disconnect_is_idempotent_and_leaves_the_client_closed() -> None:
    client = BulletClient()
    client.disconnect()
    assert client.id == -1
    client.disconnect()
    assert client.id == -1


def test_a_closed_client_reaches_no_world_even_one_that_took_its_id() -> None:
    client = BulletClient()
    assert client.getNumBodies() == 0  # bound to its world from now on
    client.disconnect()
    with BulletClient() as other:
        shape = other.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.1, 0.1, 0.1])
        other.createMultiBody(1.0, shape, -1, [0, 0, 1])
        try:
            count = client.getNumBodies()
        except pybullet.error:
            count = None
        assert count in (None, 0) and other.getNumBodies() == 1


def test_importing_and_connecting_print_nothing_on_stdout() -> None:
    code = (
        "from idfra.bullet import BulletClient\nwith BulletClient() as c:\n    c.stepSimulation()\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == ""
