"""Chat Completions messages: text and images as base64 data URLs, and walking them back."""

from __future__ import annotations

import base64
import binascii
import copy
import hashlib
import io
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from PIL import Image

from idfra.config import IMAGE_DETAILS, LLM_IMAGE_DETAIL, ImageDetail
from idfra.errors import InputError

Message = dict[str, Any]
ImageFormat = Literal["png", "jpeg"]
ImageInput = str | Path | bytes | Image.Image | np.ndarray

MIME_BY_FORMAT: dict[str, str] = {"png": "image/png", "jpeg": "image/jpeg"}
EXTENSION_BY_MIME: dict[str, str] = {"image/png": "png", "image/jpeg": "jpg"}


@dataclass(frozen=True)
class ImageRef:
    """An image found in a message: its bytes, MIME type, requested detail and content hash."""

    mime: str
    data: bytes
    detail: str | None
    sha256: str


def system_message(text: str) -> Message:
    """A system message."""
    return {"role": "system", "content": text}


def assistant_message(text: str) -> Message:
    """An assistant message (a previous answer, as a re-ask sends it back)."""
    return {"role": "assistant", "content": text}


def user_message(
    text: str,
    images: Sequence[ImageInput] = (),
    *,
    detail: ImageDetail = LLM_IMAGE_DETAIL,
    image_format: ImageFormat | None = None,
) -> Message:
    """A user message: plain text, or text followed by images.

    Without images the content is a plain string, which text-only servers accept too.

    Args:
        text: The prompt text.
        images: Paths, encoded PNG/JPEG bytes, PIL images or uint8 arrays (H×W×3 or H×W×4).
        detail: The vision detail every image asks for.
        image_format: Encoding for PIL images and arrays (PNG unless "jpeg" is asked).
    """
    if not images:
        return {"role": "user", "content": text}
    parts: list[dict[str, Any]] = [text_part(text)]
    parts += [image_part(image, detail=detail, image_format=image_format) for image in images]
    return {"role": "user", "content": parts}


def text_part(text: str) -> dict[str, Any]:
    """A text content part."""
    return {"type": "text", "text": text}


def image_part(
    image: ImageInput,
    *,
    detail: ImageDetail = LLM_IMAGE_DETAIL,
    image_format: ImageFormat | None = None,
) -> dict[str, Any]:
    """An image content part holding a base64 data URL."""
    if detail not in IMAGE_DETAILS:
        raise InputError(f"image detail must be one of {', '.join(IMAGE_DETAILS)}, got {detail!r}")
    mime, data = encode_image(image, image_format=image_format)
    url = f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"
    return {"type": "image_url", "image_url": {"url": url, "detail": detail}}


def encode_image(
    image: ImageInput, *, image_format: ImageFormat | None = None
) -> tuple[str, bytes]:
    """Encode an image as PNG or JPEG bytes; already encoded PNG/JPEG bytes pass unchanged.

    Returns:
        (mime type, encoded bytes).
    """
    if isinstance(image, str | Path):
        path = Path(image)
        try:
            raw = path.read_bytes()
        except OSError as err:
            raise InputError(f"cannot read image {path}: {err.strerror or err}") from err
        return _encoded_or_converted(raw, image_format, source=str(path))
    if isinstance(image, bytes | bytearray):
        return _encoded_or_converted(bytes(image), image_format, source="image bytes")
    if isinstance(image, np.ndarray):
        if image.dtype != np.uint8 or image.ndim not in (2, 3):
            raise InputError(
                f"an image array must be uint8 H×W, H×W×3 or H×W×4, got {image.dtype} "
                f"of shape {image.shape}"
            )
        return _encode_pil(Image.fromarray(image), image_format or "png")
    if isinstance(image, Image.Image):
        return _encode_pil(image, image_format or "png")
    raise InputError(f"unsupported image input of type {type(image).__name__}")


def sniff_mime(data: bytes) -> str | None:
    """The MIME type of PNG or JPEG bytes, else None."""
    if data.startswith(b"\x89PNG\r\n\x1a\n"):
        return "image/png"
    if data.startswith(b"\xff\xd8\xff"):
        return "image/jpeg"
    return None


def _encoded_or_converted(
    raw: bytes, image_format: ImageFormat | None, *, source: str
) -> tuple[str, bytes]:
    mime = sniff_mime(raw)
    if mime is not None and (image_format is None or MIME_BY_FORMAT[image_format] == mime):
        return mime, raw
    try:
        with Image.open(io.BytesIO(raw)) as opened:
            opened.load()
            return _encode_pil(opened, image_format or "png")
    except (OSError, ValueError) as err:
        raise InputError(f"{source} is not an image PIL can read: {err}") from err


def _encode_pil(image: Image.Image, image_format: ImageFormat) -> tuple[str, bytes]:
    if image_format not in MIME_BY_FORMAT:
        raise InputError(f"image format must be png or jpeg, got {image_format!r}")
    if image_format == "jpeg" and image.mode not in ("RGB", "L"):
        image = image.convert("RGB")  # JPEG has no alpha
    elif image_format == "png" and image.mode not in ("RGB", "RGBA", "L", "LA", "P", "1"):
        image = image.convert("RGBA")
    buffer = io.BytesIO()
    image.save(buffer, format=image_format.upper())
    return MIME_BY_FORMAT[image_format], buffer.getvalue()


def decode_data_url(url: str) -> tuple[str, bytes] | None:
    """(mime, bytes) of a base64 image data URL, or None for any other URL."""
    if not url.startswith("data:"):
        return None
    header, sep, payload = url.partition(",")
    if not sep or not header.endswith(";base64"):
        return None
    try:
        return header[len("data:") : -len(";base64")], base64.b64decode(payload, validate=True)
    except (binascii.Error, ValueError):
        return None


def map_images(
    messages: Sequence[Mapping[str, Any]], replace: Callable[[ImageRef], dict[str, Any]]
) -> list[Message]:
    """A deep copy of `messages` where every data-URL image part is replaced by `replace(ref)`."""
    mapped: list[Message] = []
    for message in messages:
        copied = copy.deepcopy(dict(message))
        content = copied.get("content")
        if isinstance(content, list):
            copied["content"] = [_mapped_part(part, replace) for part in content]
        mapped.append(copied)
    return mapped


def count_images(messages: Sequence[Mapping[str, Any]]) -> int:
    """How many image parts the messages carry."""
    return sum(
        1
        for message in messages
        if isinstance(message.get("content"), list)
        for part in message["content"]
        if isinstance(part, Mapping) and part.get("type") == "image_url"
    )


def _mapped_part(part: Any, replace: Callable[[ImageRef], dict[str, Any]]) -> Any:
    if not isinstance(part, dict) or part.get("type") != "image_url":
        return part
    image_url = part.get("image_url") or {}
    decoded = decode_data_url(str(image_url.get("url", "")))
    if decoded is None:
        return part
    mime, data = decoded
    ref = ImageRef(mime, data, image_url.get("detail"), hashlib.sha256(data).hexdigest())
    return replace(ref)
