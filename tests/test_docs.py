"""Every code block of README.md and docs/*.md runs, and prints what the text says.

Python blocks (```python) are executed top to bottom in a fresh namespace, in a
temporary working directory; a top-level expression whose line ends in a comment that
starts with a value (``# True``, ``# 63.88``) must evaluate to that value (numbers to
the digits written). Shell blocks (```bash) are checked without running the analyses:
every ``robustyaw`` command names a real subcommand, each of its options is one that
subcommand accepts, and every file of the repository it names exists.
"""

from __future__ import annotations

import ast
import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
_FENCE = re.compile(r"^```([\w+-]*)[^\n]*\n(.*?)^```", re.S | re.M)
#: blocks whose run takes longer than the default test run affords (seconds on 2 cores)
_SLOW_BLOCKS = {("README.md", "import robustyaw as ry")}


def blocks(lang: str) -> list[tuple[str, int, str]]:
    """(file name, line number, code) of every fenced block in language ``lang``."""
    out = []
    for path in DOCS:
        text = path.read_text(encoding="utf-8")
        for m in _FENCE.finditer(text):
            if m.group(1) == lang:
                line = text.count("\n", 0, m.start()) + 2
                out.append((path.name, line, m.group(2)))
    return out


def _param(name: str, line: int, code: str):
    first = code.strip().splitlines()[0]
    slow = any(name == f and first.startswith(p) for f, p in _SLOW_BLOCKS)
    return pytest.param(code, id=f"{name}:{line}",
                        marks=[pytest.mark.slow] if slow else [])


_VALUE = re.compile(r"#\s*(True|False|-?\d+(?:\.\d+)?(?:e-?\d+)?)\b")


def stated_value(source_line: str):
    """The value a line's comment states (``# True: ...`` -> True), or None.

    Examples
    --------
    >>> stated_value("x.contains(1, 2)   # True: a proof"), stated_value("f()  # no value")
    (True, None)
    >>> stated_value("r.area   # 63.88 s")
    63.88
    """
    if "#" not in source_line:
        return None
    m = _VALUE.match(source_line[source_line.index("#"):])
    if m is None:
        return None
    text = m.group(1)
    if text in ("True", "False"):
        return text == "True"
    return float(text) if "." in text or "e" in text else int(text)


def _matches(value, stated) -> bool:
    if isinstance(stated, bool):
        return value is stated  # a 0-d array or a numpy bool is not what the text says
    digits = str(stated).split("e")[0].replace("-", "").replace(".", "").lstrip("0")
    return float(f"{float(value):.{max(len(digits), 1)}g}") == float(stated)


def run_block(code: str, namespace: dict) -> list[tuple[int, object, object]]:
    """Execute ``code``; return (line, value, stated value) of each checked expression."""
    tree = ast.parse(code)
    lines = code.splitlines()
    checked = []
    for node in tree.body:
        if isinstance(node, ast.Expr):
            value = eval(compile(ast.Expression(node.value), "<doc>", "eval"), namespace)  # noqa: S307 - the repository's own documentation
            stated = stated_value(lines[node.end_lineno - 1])
            if stated is not None:
                checked.append((node.lineno, value, stated))
        else:
            exec(compile(ast.Module([node], type_ignores=[]), "<doc>", "exec"), namespace)  # noqa: S102 - the repository's own documentation
    return checked


@pytest.mark.parametrize("code", [_param(*b) for b in blocks("python")])
def test_python_block_runs_and_prints_what_the_text_says(code, tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)
    for line, value, stated in run_block(code, {"__name__": "__doc_block__"}):
        assert _matches(value, stated), f"line {line}: got {value!r}, the text says {stated!r}"


def test_every_python_block_is_collected():
    """The README's blocks are found (a fence the regex misses would silently skip one)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(blocks("python")) >= text.count("```python") >= 2


def _commands(code: str) -> list[list[str]]:
    out = []
    for raw in code.splitlines():
        line = raw.split(" #")[0].strip()
        for part in line.split("&&"):
            words = shlex.split(part)
            if words and words[0] == "robustyaw":
                out.append(words[1:])
    return out


@pytest.mark.parametrize("code", [pytest.param(c, id=f"{n}:{i}") for n, i, c in blocks("bash")])
def test_shell_block_commands_exist(code, capsys):
    from robustyaw.cli import build_parser

    parser = build_parser()
    subs = next(a for a in parser._actions if a.dest == "command").choices
    for words in _commands(code):
        assert words[0] in subs, f"`robustyaw {words[0]}` is not a subcommand"
        options = {s for a in subs[words[0]]._actions for s in a.option_strings}
        for w in words[1:]:
            if w.startswith("--"):
                assert w.split("=")[0] in options, f"`robustyaw {words[0]}` has no `{w}`"
            elif w.startswith(("examples/", "docs/", "tools/")):
                assert (ROOT / w).exists(), f"`{w}` does not exist"
    for raw in code.splitlines():
        for w in raw.split(" #")[0].split():
            if w.startswith(("examples/", "benchmarks/", "tools/")):
                assert (ROOT / w).exists(), f"`{w}` does not exist"
