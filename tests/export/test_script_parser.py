"""The URScript subset parser: exact values of what it reads, and each refusal naming its line."""

from __future__ import annotations

import pytest

from idfra.export.script_parser import (
    Assign,
    Binary,
    Block,
    Call,
    Kill,
    Name,
    Pose,
    Run,
    ScriptError,
    Unary,
    parse_script,
)

PROGRAM = """\
def build():
  set_tcp(p[0, 0, 0.1200, 0, 0, 0])
  global done = False
  thread mover():
    movel(p[0.1, -0.2, 0.3, 3.14, 0, 0], a=1.2, v=0.25)
    done = True
  end
  def guarded(target, a, v):
    m = run mover()
    while not done and tool_contact(direction=get_target_tcp_speed()) == 0:
      sync()
    end
    kill m
  end
  # a comment line
  movej([-1.5, 0.25, 1e-3, -2, .5, 3.], a=1.4, v=1.05, r=0.01)  # and a trailing one
  set_tool_digital_out(0, True)
  sleep(0.3)
end
build()
"""


def test_a_program_is_read_with_exact_values():
    script = parse_script(PROGRAM)
    body = script.main.body
    assert script.main.name == "build" and script.main.kind == "def"
    assert body[0] == Call("set_tcp", (Pose((0.0, 0.0, 0.12, 0.0, 0.0, 0.0)),), (), 2)
    assert body[1] == Assign("done", False, True, 3)
    movej = body[4]
    assert movej == Call(
        "movej",
        ([-1.5, 0.25, 0.001, -2.0, 0.5, 3.0],),
        (("a", 1.4), ("v", 1.05), ("r", 0.01)),
        16,
    )
    assert movej.keyword("r") == 0.01 and movej.keyword("t") is None
    assert body[5] == Call("set_tool_digital_out", (0.0, True), (), 17)
    assert body[6] == Call("sleep", (0.3,), (), 18)
    assert len(body) == 7


def test_blocks_nest_and_hold_their_statements():
    script = parse_script(PROGRAM)
    thread = script.definitions("thread")["mover"]
    assert thread.body[0] == Call(
        "movel", (Pose((0.1, -0.2, 0.3, 3.14, 0.0, 0.0)),), (("a", 1.2), ("v", 0.25)), 5
    )
    function = script.definitions("def")["guarded"]
    assert function.params == ("target", "a", "v")
    assert function.body[0] == Assign("m", Run("mover"), False, 9)
    loop = function.body[1]
    assert isinstance(loop, Block) and loop.kind == "while"
    contact = Call(
        "tool_contact", (), (("direction", Call("get_target_tcp_speed", (), (), 10)),), 10
    )
    assert loop.condition == Binary("and", Unary("not", Name("done")), Binary("==", contact, 0.0))
    assert loop.body == [Call("sync", (), (), 11)]
    assert function.body[2] == Kill("m", 13)


def test_negative_numbers_and_arithmetic_keep_their_signs():
    text = "def f():\n  x = -2 * 3 - -1\n  y = 1 / 4 + 2\nend\nf()\n"
    x, y = parse_script(text).main.body
    assert x == Assign("x", Binary("-", Binary("*", -2.0, 3.0), -1.0), False, 2)
    assert y == Assign("y", Binary("+", Binary("/", 1.0, 4.0), 2.0), False, 3)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("def f():\n  movej([1, 2)\nend\nf()\n", "line 2: expected ',', got ')'"),
        ("def f():\n  movel(p[1, 2, 3, 4, 5], a=1)\nend\nf()\n", "line 2: a pose is p[x, y, z"),
        ("def f():\n  movel(a=1, 2)\nend\nf()\n", "line 2: movel: a positional argument after"),
        ("def f():\n  movel(v=1, v=2)\nend\nf()\n", "line 2: movel: argument 'v' given twice"),
        ("def f():\n  sleep(1) sleep(2)\nend\nf()\n", "line 2: unexpected 'sleep'"),
        ("def f():\n  $x = 1\nend\nf()\n", "line 2: cannot read '$x = 1'"),
        ("def f():\n  3\nend\nf()\n", "line 2: a statement is a call"),
        ("def f():\n  while True:\n    sync()\nf()\n", "line 2: 'while' is never closed"),
        ("def f():\nend\nend\nf()\n", "line 3: 'end' closes nothing"),
        ("def f():\nend\n", "a program is one 'def NAME():'"),
        ("def f():\nend\ng()\n", "the program must end with a call to f()"),
        ("def f():\n  global = 1\nend\nf()\n", "line 2: expected a name, got '='"),
    ],
)
def test_text_outside_the_subset_is_refused_naming_the_line(text: str, message: str):
    with pytest.raises(ScriptError) as caught:
        parse_script(text)
    assert str(caught.value).startswith(message), str(caught.value)


def test_nesting_is_bounded():
    depth = 17
    text = "def f():\n" + "  while True:\n" * depth + "  end\n" * depth + "end\nf()\n"
    with pytest.raises(ScriptError, match="blocks nested deeper than 16"):
        parse_script(text)
