"""A parser of the URScript subset idfra writes: one statement a line, blocks closed by ``end``.

Statements: calls (``movej([...], a=1.4, v=1.05, r=0.01)``), assignments (``x = expr``,
``global x = expr``, ``t = run name()``), ``kill name``, comments, and the blocks
``def name(params):``, ``thread name():`` and ``while expr:``, each closed by ``end``.
Expressions: numbers, ``True``/``False``, names, lists ``[...]``, poses ``p[...]``, calls
with positional and keyword arguments, unary ``-`` and ``not``, and the binary ``and``,
``or``, ``==``, ``!=``, ``<``, ``>``, ``+``, ``-``, ``*``, ``/``. A program is one ``def``
followed by a call to it. Anything else is a `ScriptError` naming the line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Union

from idfra.errors import InputError

MAX_SCRIPT_LINES = 200_000  # far beyond any build's program; a longer file is refused
MAX_NESTING = 16  # blocks inside blocks


class ScriptError(InputError):
    """The text is not in the URScript subset (the message names the line)."""


@dataclass(frozen=True)
class Name:
    id: str


@dataclass(frozen=True)
class Pose:
    values: tuple[float, ...]


@dataclass(frozen=True)
class Call:
    name: str
    args: tuple[Expr, ...] = ()
    kwargs: tuple[tuple[str, Expr], ...] = ()
    line: int = 0

    def keyword(self, key: str) -> Expr | None:
        return next((v for k, v in self.kwargs if k == key), None)


@dataclass(frozen=True)
class Unary:
    op: str
    operand: Expr


@dataclass(frozen=True)
class Binary:
    op: str
    left: Expr
    right: Expr


@dataclass(frozen=True)
class Run:
    thread: str


Expr = Union[float, bool, Name, Pose, list["Expr"], Call, Unary, Binary, Run]  # noqa: UP007


@dataclass(frozen=True)
class Assign:
    name: str
    value: Expr
    is_global: bool
    line: int


@dataclass(frozen=True)
class Kill:
    name: str
    line: int


@dataclass
class Block:
    """``def``, ``thread`` or ``while``: a header and the statements up to its ``end``."""

    kind: str
    name: str  # the function or thread; "" for while
    params: tuple[str, ...] = ()
    condition: Expr | None = None
    body: list[Statement] = field(default_factory=list)
    line: int = 0


Statement = Union[Call, Assign, Kill, Block]  # noqa: UP007


@dataclass(frozen=True)
class Script:
    """The program's function (its statements) and the name of the call that runs it."""

    main: Block

    def definitions(self, kind: str) -> dict[str, Block]:
        """The ``def`` or ``thread`` blocks at the top of the program's function."""
        return {s.name: s for s in self.main.body if isinstance(s, Block) and s.kind == kind}


_TOKEN = re.compile(
    r"\s*(?:(?P<number>\d+\.\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|\d+(?:[eE][-+]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z_0-9]*)|(?P<op>==|!=|<=|>=|[-+*/<>=()\[\],:]))"
)
_KEYWORDS = frozenset({"and", "or", "not", "True", "False", "run", "kill", "global", "end"})


class _Line:
    """The tokens of one line and a cursor over them."""

    def __init__(self, text: str, number: int) -> None:
        self.number = number
        self.tokens: list[tuple[str, str]] = []
        position = 0
        stripped = text.rstrip()
        while position < len(stripped):
            match = _TOKEN.match(stripped, position)
            if match is None or match.end() == position:
                rest = stripped[position:].strip()
                raise ScriptError(f"line {number}: cannot read {rest[:30]!r}")
            kind = match.lastgroup
            assert kind is not None
            self.tokens.append((kind, match.group(kind)))
            position = match.end()
        self.at = 0

    def fail(self, what: str) -> ScriptError:
        return ScriptError(f"line {self.number}: {what}")

    def peek(self, offset: int = 0) -> tuple[str, str] | None:
        index = self.at + offset
        return self.tokens[index] if index < len(self.tokens) else None

    def take(self) -> tuple[str, str]:
        token = self.peek()
        if token is None:
            raise self.fail("the line ends too early")
        self.at += 1
        return token

    def expect(self, value: str) -> None:
        token = self.take()
        if token[1] != value:
            raise self.fail(f"expected {value!r}, got {token[1]!r}")

    def name(self) -> str:
        kind, value = self.take()
        if kind != "name" or value in _KEYWORDS:
            raise self.fail(f"expected a name, got {value!r}")
        return value

    def done(self) -> None:
        if self.peek() is not None:
            raise self.fail(f"unexpected {self.peek()[1]!r}")  # type: ignore[index]

    def accept(self, value: str) -> bool:
        token = self.peek()
        if token is not None and token[1] == value:
            self.at += 1
            return True
        return False

    # --- expressions: or < and < not < comparison < sum < product < unary < atom ------
    def expression(self) -> Expr:
        left = self._and()
        while self.accept("or"):
            left = Binary("or", left, self._and())
        return left

    def _and(self) -> Expr:
        left = self._not()
        while self.accept("and"):
            left = Binary("and", left, self._not())
        return left

    def _not(self) -> Expr:
        if self.accept("not"):
            return Unary("not", self._not())
        return self._comparison()

    def _comparison(self) -> Expr:
        left = self._sum()
        token = self.peek()
        if token is not None and token[1] in ("==", "!=", "<", ">", "<=", ">="):
            self.at += 1
            return Binary(token[1], left, self._sum())
        return left

    def _sum(self) -> Expr:
        left = self._product()
        while (token := self.peek()) is not None and token[1] in ("+", "-"):
            self.at += 1
            left = Binary(token[1], left, self._product())
        return left

    def _product(self) -> Expr:
        left = self._unary()
        while (token := self.peek()) is not None and token[1] in ("*", "/"):
            self.at += 1
            left = Binary(token[1], left, self._unary())
        return left

    def _unary(self) -> Expr:
        if self.accept("-"):
            operand = self._unary()
            if isinstance(operand, float):
                return -operand
            return Unary("-", operand)
        return self._atom()

    def _atom(self) -> Expr:
        kind, value = self.take()
        if kind == "number":
            return float(value)
        if value == "True" or value == "False":
            return value == "True"
        if value == "(":
            inner = self.expression()
            self.expect(")")
            return inner
        if value == "[":
            return self._items("]")
        if value == "run":
            thread = self.name()
            self.expect("(")
            self.expect(")")
            return Run(thread)
        if kind != "name" or value in _KEYWORDS:
            raise self.fail(f"unexpected {value!r}")
        if value == "p" and self.accept("["):
            items = self._items("]")
            if len(items) != 6 or not all(isinstance(v, float) for v in items):
                raise self.fail("a pose is p[x, y, z, rx, ry, rz] of six numbers")
            return Pose(tuple(float(v) for v in items))  # type: ignore[arg-type]
        if self.accept("("):
            return self._call(value)
        return Name(value)

    def _items(self, close: str) -> list[Expr]:
        items: list[Expr] = []
        if self.accept(close):
            return items
        while True:
            items.append(self.expression())
            if self.accept(close):
                return items
            self.expect(",")

    def _call(self, name: str) -> Call:
        args: list[Expr] = []
        kwargs: list[tuple[str, Expr]] = []
        if not self.accept(")"):
            while True:
                token, after = self.peek(), self.peek(1)
                if token is not None and token[0] == "name" and after == ("op", "="):
                    key = self.name()
                    self.expect("=")
                    if any(k == key for k, _ in kwargs):
                        raise self.fail(f"{name}: argument {key!r} given twice")
                    kwargs.append((key, self.expression()))
                elif kwargs:
                    raise self.fail(f"{name}: a positional argument after a keyword one")
                else:
                    args.append(self.expression())
                if self.accept(")"):
                    break
                self.expect(",")
        return Call(name, tuple(args), tuple(kwargs), self.number)


def _statement(line: _Line) -> Statement | tuple[str, Block] | None:
    """One line: a statement, a block header (``("open", block)``), or ``end`` (None)."""
    first = line.peek()
    assert first is not None
    if first[1] == "end":
        line.take()
        line.done()
        return None
    if first[1] in ("def", "thread"):
        line.take()
        name = line.name()
        line.expect("(")
        params: list[str] = []
        if not line.accept(")"):
            while True:
                params.append(line.name())
                if line.accept(")"):
                    break
                line.expect(",")
        line.expect(":")
        line.done()
        return ("open", Block(first[1], name, tuple(params), line=line.number))
    if first[1] == "while":
        line.take()
        condition = line.expression()
        line.expect(":")
        line.done()
        return ("open", Block("while", "", condition=condition, line=line.number))
    if first[1] == "kill":
        line.take()
        kill = Kill(line.name(), line.number)
        line.done()
        return kill
    is_global = line.accept("global")
    if is_global or line.peek(1) == ("op", "="):
        name = line.name()
        line.expect("=")
        value = line.expression()
        line.done()
        return Assign(name, value, is_global, line.number)
    expr = line.expression()
    line.done()
    if not isinstance(expr, Call):
        raise line.fail("a statement is a call, an assignment, a block or end")
    return expr


def parse_script(text: str) -> Script:
    """The program in ``text``.

    Raises:
        ScriptError: naming the line that is not in the subset.
    """
    lines = text.splitlines()
    if len(lines) > MAX_SCRIPT_LINES:
        raise ScriptError(f"a program of {len(lines)} lines is longer than {MAX_SCRIPT_LINES}")
    top: list[Statement] = []
    stack: list[Block] = []
    for number, raw in enumerate(lines, start=1):
        code = raw.split("#", 1)[0]
        if not code.strip():
            continue
        line = _Line(code, number)
        parsed = _statement(line)
        if parsed is None:
            if not stack:
                raise ScriptError(f"line {number}: 'end' closes nothing")
            block = stack.pop()
            (stack[-1].body if stack else top).append(block)
        elif isinstance(parsed, tuple):
            if len(stack) >= MAX_NESTING:
                raise ScriptError(f"line {number}: blocks nested deeper than {MAX_NESTING}")
            stack.append(parsed[1])
        else:
            (stack[-1].body if stack else top).append(parsed)
    if stack:
        raise ScriptError(f"line {stack[-1].line}: '{stack[-1].kind}' is never closed by 'end'")
    if len(top) != 2 or not isinstance(top[0], Block) or top[0].kind != "def":
        raise ScriptError("a program is one 'def NAME():' ... 'end' and then 'NAME()'")
    main, call = top
    assert isinstance(main, Block)
    if not (isinstance(call, Call) and call.name == main.name and not call.args):
        raise ScriptError(f"the program must end with a call to {main.name}()")
    return Script(main)
