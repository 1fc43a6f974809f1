"""`idfra render`: a plan becomes a PNG file."""

from pathlib import Path

from tests.cli_runner import idfra

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "giraffe_plan.json"


def test_render_writes_a_png(tmp_path):
    out = tmp_path / "r.png"
    result = idfra("render", str(EXAMPLE), "--out", str(out), "--view", "front")
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
