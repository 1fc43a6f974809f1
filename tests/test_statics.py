import math

import numpy as np
import pytest

from idfra.config import PHYSICS
from idfra.statics import (
    GROUND_BODY,
    Contact,
    RigidBlock,
    check_equilibrium,
    plan_contacts,
    prefix_equilibria,
    solve_equilibrium,
)
from tests.plans import cuboid, cylinder, plan

CUBE = (25, 25, 25)
SLAB = (50, 25, 25)


def test_block_centred_on_a_block_is_in_equilibrium():
    result = check_equilibrium(plan(cuboid(0, 0, 12.5, CUBE), cuboid(0, 0, 37.5, CUBE)))
    assert result.equilibrium and result.unbalanced == []


def test_overhang_just_inside_the_edge_balances():
    blocks = plan(cuboid(0, 0, 12.5, CUBE), cuboid(12.3, 0, 37.5, CUBE))
    assert check_equilibrium(blocks).equilibrium


def test_overhang_just_outside_the_edge_names_the_top_block():
    result = check_equilibrium(plan(cuboid(0, 0, 12.5, CUBE), cuboid(12.7, 0, 37.5, CUBE)))
    assert not result.equilibrium and result.unbalanced == [1]


def test_floating_block_cannot_be_balanced():
    result = check_equilibrium(plan(cuboid(0, 0, 12.5, CUBE), cuboid(80, 0, 60, CUBE)))
    assert result.unbalanced == [1]


def test_cylinder_on_a_cube_tips_once_its_centre_passes_the_edge():
    inside = plan(cuboid(0, 0, 12.5, CUBE), cylinder(12.0, 0, 35, 10, 20))
    outside = plan(cuboid(0, 0, 12.5, CUBE), cylinder(13.0, 0, 35, 10, 20))
    assert check_equilibrium(inside).equilibrium
    assert not check_equilibrium(outside).equilibrium


def _block_on_ramp(slope_rad: float, friction: float, facets: int) -> bool:
    """A 1 kg block on a plane tilted about y: stable iff tan(slope) <= friction."""
    normal = np.array([-math.sin(slope_rad), 0.0, math.cos(slope_rad)])
    tangent = np.array([math.cos(slope_rad), 0.0, math.sin(slope_rad)])
    side = np.array([0.0, 1.0, 0.0])
    com = 0.01 * normal
    corners = [0.01 * (sx * tangent + sy * side) for sx in (-1, 1) for sy in (-1, 1)]
    contact = Contact(0, GROUND_BODY, np.asarray(corners), normal, friction)
    return solve_equilibrium([RigidBlock(1.0, com, 0.02)], [contact], facets=facets).equilibrium


@pytest.mark.parametrize(
    ("facets", "kept"),
    [(6, math.cos(math.pi / 6)), (8, 1.0), (10, math.cos(math.pi / 10)), (16, 1.0)],
)
def test_friction_limited_block_on_a_ramp_slides_at_the_inscribed_cone(facets, kept):
    """Friction must act uphill, at 270° from the first pyramid edge (``_tangents``). With 8
    or 16 facets an edge lies there (kept: all of μ); with 6 or 10 it lies midway between
    two edges, where the inscribed pyramid keeps cos(π/facets) of μ. The block holds just
    below the limit and slides just above it."""
    mu = 0.25
    limit = kept * mu
    assert _block_on_ramp(math.atan(0.999 * limit), mu, facets)
    assert not _block_on_ramp(math.atan(1.001 * limit), mu, facets)


def _lean(lateral_friction: float) -> bool:
    """A cube past its support's edge, leaning on a taller neighbour: friction holds it."""
    from dataclasses import replace

    blocks = plan(
        cuboid(0, 0, 12.5, CUBE),
        cuboid(40, 0, 25, (25, 25, 50)),
        cuboid(15, 0, 37.5, CUBE),
    )
    params = replace(PHYSICS, lateral_friction=lateral_friction)
    return check_equilibrium(blocks, params).equilibrium


def test_friction_limited_lean_holds_with_enough_friction_only():
    assert _lean(0.5)  # mu 0.25 for the pair: the base carries the neighbour's push
    assert not _lean(0.2)  # mu 0.04: the base slides out


def test_leaning_cube_touches_its_neighbour_through_a_side_face():
    blocks, contacts = plan_contacts(
        plan(cuboid(0, 0, 12.5, CUBE), cuboid(40, 0, 25, (25, 25, 50)), cuboid(15, 0, 37.5, CUBE))
    )
    side = [c for c in contacts if abs(c.normal[2]) < 1e-9]
    assert len(side) == 1 and {side[0].body, side[0].other} == {1, 2}
    # the normal pushes the leaning cube (body) away from the neighbour, along -x
    pushed = side[0].body
    assert side[0].normal[0] == pytest.approx(-1.0 if pushed == 2 else 1.0)
    assert len(blocks) == 3


def _arch() -> list[dict]:
    """Two corbelled halves, each past tipping alone, meeting side by side at x = 0."""
    return [
        cuboid(-60, 0, 12.5, SLAB),
        cuboid(-42, 0, 37.5, SLAB),
        cuboid(-25, 0, 62.5, SLAB),
        cuboid(60, 0, 12.5, SLAB),
        cuboid(42, 0, 37.5, SLAB),
        cuboid(25, 0, 62.5, SLAB),
    ]


def test_arch_like_bridge_stands_only_when_both_halves_meet():
    prefixes = prefix_equilibria(plan(*_arch()))
    assert not prefixes[2].equilibrium  # the left half alone tips inwards
    assert not prefixes[4].equilibrium
    assert prefixes[5].equilibrium


def test_deck_on_two_piers_balances_but_not_on_one():
    pier = (25, 25, 50)
    deck = cuboid(0, 0, 62.5, (125, 25, 25))
    assert check_equilibrium(
        plan(cuboid(-50, 0, 25, pier), cuboid(50, 0, 25, pier), deck)
    ).equilibrium
    assert not check_equilibrium(plan(cuboid(-50, 0, 25, pier), deck)).equilibrium


def test_counterweighted_cantilever_needs_its_counterweight():
    blocks = plan(
        cuboid(0, 0, 25, (25, 25, 50)),
        cuboid(30, 0, 62.5, (100, 25, 25)),
        cuboid(-10, 0, 87.5, SLAB),
        cuboid(-10, 0, 112.5, SLAB),
    )
    verdicts = [r.equilibrium for r in prefix_equilibria(blocks)]
    assert verdicts == [True, False, False, True]
