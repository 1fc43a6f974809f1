"""Message builders: text, images as data URLs, and the retry-after parser."""

from __future__ import annotations

import base64
import io
from datetime import UTC, datetime, timedelta
from email.utils import format_datetime

import numpy as np
import pytest
from PIL import Image

from idfra.errors import InputError
from idfra.llm import encode_image, image_part, retry_after_seconds, user_message


def test_a_text_only_user_message_is_a_plain_string():
    assert user_message("Describe a giraffe.") == {"role": "user", "content": "Describe a giraffe."}


def test_a_user_message_puts_text_before_images():
    content = user_message("Look.", [np.zeros((4, 4, 3), dtype=np.uint8)])["content"]
    assert [part["type"] for part in content] == ["text", "image_url"]
    assert content[1]["image_url"]["detail"] == "auto"


def test_an_rgb_array_becomes_a_png_that_decodes_to_the_same_pixels():
    pixels = np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)
    url = image_part(pixels)["image_url"]["url"]
    assert url.startswith("data:image/png;base64,")
    decoded = Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1])))
    assert np.array_equal(np.asarray(decoded), pixels)


def test_an_rgba_image_can_be_sent_as_jpeg():
    mime, data = encode_image(Image.new("RGBA", (4, 4), (1, 2, 3, 128)), image_format="jpeg")
    assert mime == "image/jpeg"
    assert data.startswith(b"\xff\xd8\xff")


def test_png_bytes_pass_unchanged():
    buffer = io.BytesIO()
    Image.new("RGB", (3, 3)).save(buffer, format="PNG")
    assert encode_image(buffer.getvalue()) == ("image/png", buffer.getvalue())


def test_other_image_formats_are_converted_to_png(tmp_path):
    path = tmp_path / "frame.gif"
    Image.new("RGB", (3, 3), (9, 9, 9)).save(path, format="GIF")
    mime, data = encode_image(path)
    assert mime == "image/png"
    assert data.startswith(b"\x89PNG")


@pytest.mark.parametrize(
    ("image", "problem"),
    [
        (b"not an image", "not an image"),
        ("/nonexistent/frame.png", "cannot read image"),
        (np.zeros((2, 2), dtype=np.float32), "uint8"),
        (42, "unsupported image input"),
    ],
)
def test_a_bad_image_is_an_input_error(image: object, problem: str):
    with pytest.raises(InputError, match=problem):
        image_part(image)  # type: ignore[arg-type]


def test_an_unknown_detail_is_an_input_error():
    with pytest.raises(InputError, match="detail"):
        image_part(np.zeros((2, 2, 3), dtype=np.uint8), detail="ultra")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("headers", "seconds"),
    [
        ({"retry-after": "2"}, 2.0),
        ({"retry-after": "0.01"}, 0.01),
        ({"retry-after-ms": "250"}, 0.25),
        ({"retry-after": "soon"}, None),
        ({}, None),
    ],
)
def test_retry_after_reads_seconds(headers: dict[str, str], seconds: float | None):
    assert retry_after_seconds(headers) == seconds


def test_retry_after_reads_an_http_date():
    now = datetime(2026, 1, 1, 12, 0, 0, tzinfo=UTC)
    header = format_datetime(now + timedelta(seconds=30), usegmt=True)
    assert retry_after_seconds({"retry-after": header}, now=now) == pytest.approx(30.0)
    past = format_datetime(now - timedelta(seconds=30), usegmt=True)
    assert retry_after_seconds({"retry-after": past}, now=now) == 0.0
