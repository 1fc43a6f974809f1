"""`cli/app.py`: the shared options feed one settings object, file < environment < command line."""

from __future__ import annotations

import json
import os

import pytest
import typer
from typer.testing import CliRunner

from idfra.cli.app import BaseUrlOption, ModelOption, model_settings, print_json
from tests.cli_runner import idfra_in_process, is_model_env


def settings_app() -> typer.Typer:
    """A one-command app that prints the model settings its options resolve to."""
    app = typer.Typer()

    @app.command()
    def show(ctx: typer.Context, model: ModelOption = None, base_url: BaseUrlOption = None):
        settings = model_settings(ctx, model=model, base_url=base_url)
        typer.echo(json.dumps([settings.model, settings.base_url]))

    return app


def resolved(*args: str, env: dict[str, str], file: dict[str, str]) -> list[str | None]:
    done = CliRunner().invoke(settings_app(), list(args), env=env, default_map=file)
    assert done.exit_code == 0, done.output
    return json.loads(done.stdout)


@pytest.fixture(autouse=True)
def _no_model_env(monkeypatch):
    for name in [k for k in os.environ if is_model_env(k)]:
        monkeypatch.delenv(name)


def test_config_file_then_environment_then_command_line():
    file = {"model": "file-model", "base_url": "http://file/v1"}
    assert resolved(env={}, file=file) == ["file-model", "http://file/v1"]
    env = {"IDFRA_MODEL": "env-model"}
    assert resolved(env=env, file=file) == ["env-model", "http://file/v1"]
    assert resolved("--model", "cli-model", env=env, file=file) == ["cli-model", "http://file/v1"]


def test_print_json_refuses_nan(capsys):
    print_json({"ok": True})
    assert json.loads(capsys.readouterr().out) == {"ok": True}
    with pytest.raises(ValueError):
        print_json({"x": float("nan")})


def test_config_file_naming_no_command_is_one_line_exit_2(tmp_path):
    config = tmp_path / "idfra.toml"
    config.write_text('[runn]\nmodel = "x"\n')
    done = idfra_in_process("--config", str(config), "blocksets")
    assert done.returncode == 2 and "[runn]" in done.stderr
    assert done.stderr.count("\n") == 1
