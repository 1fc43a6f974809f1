"""Passwords and keys never reach a file or a terminal."""

from __future__ import annotations

from idfra.llm.secrets import REDACTED, Redactor, redact_url, url_secrets


def test_a_url_password_is_redacted_and_the_rest_kept():
    assert redact_url("http://al:pw-1234@host:8/v1") == f"http://al:{REDACTED}@host:8/v1"
    assert redact_url("https://host/v1") == "https://host/v1"
    assert redact_url("http://al@host/v1") == "http://al@host/v1"  # a user alone is no secret
    assert "pw" not in redact_url("al:pw@host")  # not a URL, still no password
    assert "pw" not in redact_url("http://[::1:pw@host")  # unparseable, still no password


def test_the_secrets_of_a_url_include_the_percent_decoded_password():
    assert url_secrets("http://al:p%40ss-word@host/v1") == ["p%40ss-word", "p@ss-word"]
    assert url_secrets("http://host/v1") == url_secrets(None) == []


def test_the_redactor_replaces_long_secrets_first_and_their_json_escapes():
    redactor = Redactor(["sk-abcd", "sk-abcdefgh", 'quo"te-1'])
    assert redactor.text("key sk-abcdefgh and sk-abcd") == f"key {REDACTED} and {REDACTED}"
    assert redactor.text('{"e": "quo\\"te-1"}') == f'{{"e": "{REDACTED}"}}'
    assert not Redactor(["abc", ""])  # too short to replace everywhere
