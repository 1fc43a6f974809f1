"""The URScript subset parser at its edges: every operator and precedence, the bounds, and
each refusal word for word."""

from __future__ import annotations

import pytest

from idfra.export import script_parser
from idfra.export.script_parser import (
    Assign,
    Binary,
    Block,
    Call,
    Name,
    Pose,
    Run,
    ScriptError,
    Unary,
    parse_script,
)


def _value(expression: str):
    """What ``x = expression`` assigns, read as the only statement of a program."""
    [statement] = parse_script(f"def f():\n  x = {expression}\nend\nf()\n").main.body
    assert isinstance(statement, Assign) and statement.line == 2 and not statement.is_global
    return statement.value


@pytest.mark.parametrize("op", ["==", "!=", "<", ">", "<=", ">="])
def test_each_comparison_is_read_with_its_operator(op: str):
    assert _value(f"a {op} 2") == Binary(op, Name("a"), 2.0)


def test_operators_bind_as_in_urscript():
    assert _value("a or b and not c") == Binary(
        "or", Name("a"), Binary("and", Name("b"), Unary("not", Name("c")))
    )
    assert _value("a or b or c") == Binary("or", Binary("or", Name("a"), Name("b")), Name("c"))
    assert _value("a and b and c") == Binary("and", Binary("and", Name("a"), Name("b")), Name("c"))
    assert _value("not not a") == Unary("not", Unary("not", Name("a")))
    assert _value("1 + 2 * 3 < 4 - 5 / 6") == Binary(
        "<", Binary("+", 1.0, Binary("*", 2.0, 3.0)), Binary("-", 4.0, Binary("/", 5.0, 6.0))
    )
    assert _value("1 - 2 - 3") == Binary("-", Binary("-", 1.0, 2.0), 3.0)
    assert _value("8 / 4 * 2") == Binary("*", Binary("/", 8.0, 4.0), 2.0)
    assert _value("(1 + 2) * 3") == Binary("*", Binary("+", 1.0, 2.0), 3.0)
    assert _value("-a") == Unary("-", Name("a"))
    assert _value("--2") == 2.0
    assert _value("-(1)") == -1.0


def test_atoms_read_as_numbers_truth_values_lists_poses_calls_and_threads():
    assert _value("2.5e1") == 25.0 and _value(".5E-1") == 0.05 and _value("7") == 7.0
    assert _value("True") is True and _value("False") is False
    assert _value("[]") == [] and _value("[1, [2], a]") == [1.0, [2.0], Name("a")]
    assert _value("p[1, 2, 3, -4, 5, 6]") == Pose((1.0, 2.0, 3.0, -4.0, 5.0, 6.0))
    assert _value("p") == Name("p")
    assert _value("f()") == Call("f", (), (), 2)
    assert _value("f(1, g(2), k=[3])") == Call(
        "f", (1.0, Call("g", (2.0,), (), 2)), (("k", [3.0]),), 2
    )
    assert _value("run t()") == Run("t")


def test_blocks_read_their_names_parameters_and_conditions():
    text = (
        "def main():\n  thread t():\n    sync()\n  end\n  def g(a, b):\n  end\n"
        "  while x < 1:\n  end\nend\nmain()\n"
    )
    script = parse_script(text)
    assert script.main == Block(
        "def",
        "main",
        (),
        None,
        [
            Block("thread", "t", (), None, [Call("sync", (), (), 3)], 2),
            Block("def", "g", ("a", "b"), None, [], 5),
            Block("while", "", (), Binary("<", Name("x"), 1.0), [], 7),
        ],
        1,
    )
    assert set(script.definitions("def")) == {"g"}
    assert set(script.definitions("thread")) == {"t"}


def _refusal(body: str) -> str:
    with pytest.raises(ScriptError) as caught:
        parse_script(f"def f():\n  {body}\nend\nf()\n")
    return str(caught.value)


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("movel(p[1, 2, 3, 4, 5], a=1)", "line 2: a pose is p[x, y, z, rx, ry, rz] of six numbers"),
        ("movel(p[1, 2, 3, 4, 5, a])", "line 2: a pose is p[x, y, z, rx, ry, rz] of six numbers"),
        (
            "movel(p[1, 2, 3, 4, 5, 6, 7])",
            "line 2: a pose is p[x, y, z, rx, ry, rz] of six numbers",
        ),
        ("movel(a=1, 2)", "line 2: movel: a positional argument after a keyword one"),
        ("movel(v=1, v=2)", "line 2: movel: argument 'v' given twice"),
        ("movel(1, 2", "line 2: the line ends too early"),
        ("x = (1 + 2", "line 2: the line ends too early"),
        ("x = [1 2]", "line 2: expected ',', got '2'"),
        ("x = and", "line 2: unexpected 'and'"),
        ("x = end", "line 2: unexpected 'end'"),
        ("x = )", "line 2: unexpected ')'"),
        ("x = run 1()", "line 2: expected a name, got '1'"),
        ("x = run t", "line 2: the line ends too early"),
        ("x = run t(1)", "line 2: expected ')', got '1'"),
        ("kill", "line 2: the line ends too early"),
        ("kill m n", "line 2: unexpected 'n'"),
        ("end = 1", "line 2: unexpected '='"),
        ("global x 1", "line 2: expected '=', got '1'"),
        ("x = 1 2", "line 2: unexpected '2'"),
        ("a", "line 2: a statement is a call, an assignment, a block or end"),
        ("$x = 1", "line 2: cannot read '$x = 1'"),
        ("x = 1 ; " + "y" * 40, "line 2: cannot read '; " + "y" * 28 + "'"),
    ],
)
def test_a_statement_outside_the_subset_is_refused_word_for_word(body: str, message: str):
    assert _refusal(body) == message


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("def f(:\nend\nf()\n", "line 1: expected a name, got ':'"),
        ("def f(a b):\nend\nf()\n", "line 1: expected ',', got 'b'"),
        ("def f()\nend\nf()\n", "line 1: the line ends too early"),
        ("def f(): x\nend\nf()\n", "line 1: unexpected 'x'"),
        ("def f():\n  while x\n  end\nend\nf()\n", "line 2: the line ends too early"),
        ("def f():\n  while x: y\n  end\nend\nf()\n", "line 2: unexpected 'y'"),
        ("def f():\nend x\nf()\n", "line 2: unexpected 'x'"),
        ("def f():\n  thread t():\nend\nf()\n", "line 1: 'def' is never closed by 'end'"),
        ("def f():\nend\nend\nf()\n", "line 3: 'end' closes nothing"),
        ("def f():\nend\n", "a program is one 'def NAME():' ... 'end' and then 'NAME()'"),
        ("thread f():\nend\nf()\n", "a program is one 'def NAME():' ... 'end' and then 'NAME()'"),
        ("f()\nf()\n", "a program is one 'def NAME():' ... 'end' and then 'NAME()'"),
        ("def f():\nend\nf()\nf()\n", "a program is one 'def NAME():' ... 'end' and then 'NAME()'"),
        ("def f():\nend\ng()\n", "the program must end with a call to f()"),
        ("def f():\nend\nf(1)\n", "the program must end with a call to f()"),
        ("def f():\nend\nx = f()\n", "the program must end with a call to f()"),
    ],
)
def test_a_program_outside_the_subset_is_refused_word_for_word(text: str, message: str):
    with pytest.raises(ScriptError) as caught:
        parse_script(text)
    assert str(caught.value) == message


def test_comments_and_blank_lines_are_skipped_and_lines_keep_their_numbers():
    text = "# header\n\ndef f():   \n  # note\n  sync()  # why # and why not\n\nend\nf()\n"
    assert parse_script(text).main == Block("def", "f", (), None, [Call("sync", (), (), 5)], 3)


def test_nesting_is_bounded_at_sixteen_blocks():
    def nested(depth: int) -> str:
        return (
            "def f():\n" + "  while True:\n" * (depth - 1) + "  end\n" * (depth - 1) + "end\nf()\n"
        )

    assert parse_script(nested(16)).main.body[0].kind == "while"  # type: ignore[union-attr]
    with pytest.raises(ScriptError) as caught:
        parse_script(nested(17))
    assert str(caught.value) == "line 17: blocks nested deeper than 16"


def test_the_length_of_a_program_is_bounded(monkeypatch):
    monkeypatch.setattr(script_parser, "MAX_SCRIPT_LINES", 4)
    assert parse_script("def f():\n  sync()\nend\nf()\n").main.name == "f"
    with pytest.raises(ScriptError) as caught:
        parse_script("def f():\n  sync()\n  sync()\nend\nf()\n")
    assert str(caught.value) == "a program of 5 lines is longer than 4"
