"""Block types in the orientations the archetypes use."""

from __future__ import annotations

from idfra.agents.offline.orientations import laid_long_x, long_x, long_y, native
from tests.agents.offline.blocksets import cuboids

SLAB, PANEL = cuboids(slab=(70, 90, 20, 1), panel=(20, 140, 80, 1)).types


def test_upright_turns_keep_the_height_and_need_no_reorientation():
    assert native(SLAB).dims == (70, 90, 20)
    assert long_x(SLAB).dims == (90, 70, 20)
    assert long_y(SLAB).dims == (70, 90, 20)
    assert long_x(SLAB).turned().dims == (70, 90, 20)
    assert not long_x(PANEL).reoriented


def test_laying_a_block_down_puts_its_longest_side_along_x():
    laid = laid_long_x(PANEL)
    assert laid.dims == (140, 80, 20)
    assert laid.reoriented
