"""What must never reach a file or a terminal: API keys and the password of a base URL."""

from __future__ import annotations

import json
from collections.abc import Iterable
from urllib.parse import unquote, urlsplit, urlunsplit

REDACTED = "[redacted]"
MIN_SECRET_CHARS = 4  # shorter strings are replaced only inside their URL, not in all text


def url_secrets(url: str | None) -> list[str]:
    """The password in `url` (as written and percent-decoded), or nothing."""
    if not url:
        return []
    try:
        password = urlsplit(url).password
    except ValueError:
        return []
    if not password:
        return []
    return sorted({password, unquote(password)}, key=len, reverse=True)


def redact_url(url: str) -> str:
    """`url` with any password replaced by `REDACTED` (``http://user:[redacted]@host/v1``)."""
    try:
        parts = urlsplit(url)
        password = parts.password
        user = parts.username
    except ValueError:
        return _redact_userinfo(url)
    if password is None:
        return _redact_userinfo(url) if "@" in url and user is None else url
    host = parts.netloc.rsplit("@", 1)[1]
    return urlunsplit(parts._replace(netloc=f"{user or ''}:{REDACTED}@{host}"))


def _redact_userinfo(text: str) -> str:
    """For a string that does not parse as a URL: drop whatever stands before an '@'."""
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "", text
    authority, slash, path = rest.partition("/")
    if "@" in authority:
        authority = f"{REDACTED}@{authority.rsplit('@', 1)[1]}"
    return f"{scheme}{sep}{authority}{slash}{path}"


class Redactor:
    """Replaces every known secret in a text; `Redactor(["sk-..."]).text(message)`."""

    def __init__(self, secrets: Iterable[str] = ()) -> None:
        unique = {s for s in secrets if s and len(s) >= MIN_SECRET_CHARS}
        unique |= {json.dumps(s, ensure_ascii=False)[1:-1] for s in unique}  # as JSON writes it
        self.secrets = sorted(unique, key=len, reverse=True)  # longest first: no partial leaks

    def text(self, value: str) -> str:
        for secret in self.secrets:
            value = value.replace(secret, REDACTED)
        return value

    def __bool__(self) -> bool:
        return bool(self.secrets)
