"""Renders: planned colours on the table, views that differ, settling that moves blocks."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from idfra.errors import InputError
from idfra.plan import parse_plan
from idfra.render import (
    BACKGROUND_RGB,
    render_plan,
    render_plan_fitted,
    save_png,
    structure_fill,
)
from tests.experiment.helpers import CUBE, GIRAFFE_PLAN
from tests.plans import cuboid


def _plan(color: list[float], x: float = 0.0):  # type: ignore[no-untyped-def]
    block = cuboid(x, 0.0, 25.0, (50.0, 50.0, 50.0))
    block["color"] = color
    return parse_plan({"blocks": [block]}, source="test")


def _share(image: np.ndarray, rgb: tuple[int, int, int], tol: int = 60) -> float:
    distance = np.abs(image.astype(int) - np.asarray(rgb)).sum(axis=2)
    return float((distance < tol).mean())


def test_render_is_square_rgb_with_background_where_nothing_is() -> None:
    image = render_plan(_plan([1.0, 0.0, 0.0]), size=96)
    assert image.shape == (96, 96, 3) and image.dtype == np.uint8
    assert tuple(image[0, 0]) == BACKGROUND_RGB


def test_a_red_block_renders_red_and_a_blue_block_blue() -> None:
    red = render_plan(_plan([1.0, 0.0, 0.0]), view="front", size=96)
    blue = render_plan(_plan([0.0, 0.0, 1.0]), view="front", size=96)
    assert _share(red, (200, 0, 0), tol=150) > 0.01
    assert _share(red, (0, 0, 200), tol=150) < 0.001
    assert _share(blue, (0, 0, 200), tol=150) > 0.01


def test_views_see_the_same_plan_differently() -> None:
    plan = _plan([1.0, 0.0, 0.0], x=60.0)
    images = {view: render_plan(plan, view=view, size=64) for view in ("iso", "front", "top")}
    assert not np.array_equal(images["iso"], images["front"])
    assert not np.array_equal(images["front"], images["top"])


def test_settling_lets_a_floating_block_fall() -> None:
    block = cuboid(0.0, 0.0, 150.0, (50.0, 50.0, 50.0))
    plan = parse_plan({"blocks": [block]}, source="test")
    assert not np.array_equal(
        render_plan(plan, view="front", size=64),
        render_plan(plan, view="front", size=64, settle=True),
    )


def test_unknown_view_is_an_input_error_naming_the_choices() -> None:
    with pytest.raises(InputError, match=r"unknown view 'diagonal'.*iso"):
        render_plan(_plan([1.0, 0.0, 0.0]), view="diagonal", size=32)


def test_save_png_writes_a_readable_image(tmp_path) -> None:  # type: ignore[no-untyped-def]
    image = render_plan(_plan([0.0, 1.0, 0.0]), size=48)
    path = tmp_path / "deep" / "render.png"
    save_png(image, path)
    assert np.array_equal(np.asarray(Image.open(path).convert("RGB")), image)


@pytest.mark.parametrize("blocks", ["giraffe", "one cube"])
def test_fitted_render_fills_at_least_sixty_percent_of_the_shorter_side(blocks: str) -> None:
    if blocks == "giraffe":
        plan = parse_plan(json.loads(GIRAFFE_PLAN.read_text()), source="giraffe")
    else:
        plan = parse_plan([CUBE], source="cube")
    fitted = render_plan_fitted(plan, size=256)
    assert fitted.image.shape == (256, 256, 3)
    assert 0.6 <= fitted.fill <= 0.95


def test_structure_fill_is_the_longer_side_of_the_masked_box() -> None:
    mask = np.zeros((100, 200), dtype=bool)
    mask[10:40, 50:130] = True  # 30 rows, 80 columns
    assert structure_fill(mask) == 0.8
    assert structure_fill(np.zeros((4, 4), dtype=bool)) == 0.0
