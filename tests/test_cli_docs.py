"""The command-line docs are checked against the real parser.

- docs/cli.md's option reference is what tools/cli_reference.py generates from the parser;
- every option ``--help`` shows for a command is in that command's table, and every option
  docs/cli.md names exists;
- every command line in a code block of the README or docs/ parses with the real parser (a
  synopsis such as ``affordnav explain SCENE [--top K]`` names only options that exist), and
  no documented command leaves an output among the tracked examples.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import importlib.util
import io
import re
import shlex
from pathlib import Path
from types import ModuleType

import pytest

from affordnav.cli import build_parser

ROOT = Path(__file__).resolve().parent.parent
CLI_MD = ROOT / "docs" / "cli.md"
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
OPTION = re.compile(r"(?<![\w`/-])(--?[A-Za-z][\w-]*)")


def _tool() -> ModuleType:
    spec = importlib.util.spec_from_file_location("cli_reference",
                                                  ROOT / "tools" / "cli_reference.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


TOOL = _tool()
PARSER = build_parser(None)
COMMANDS: dict[str, argparse.ArgumentParser] = dict(TOOL.commands(PARSER))


def test_cli_md_reference_is_the_parser() -> None:
    document = CLI_MD.read_text(encoding="utf-8")
    assert TOOL.replaced(document, TOOL.reference(PARSER)) == document, (
        "docs/cli.md's option reference differs from the parser: run "
        "python tools/cli_reference.py")


def _help_options(parser: argparse.ArgumentParser) -> set[str]:
    """The options as ``--help`` prints them (its option lines, not its prose)."""
    options = set()
    for line in parser.format_help().splitlines():
        match = re.match(r"\s{2}(-[^ ].*?)(?:\s{2,}|$)", line)
        if match:
            options |= {o for o in OPTION.findall(match.group(1)) if not o.isupper()}
    return options - {"-h", "--help"}


def _section_tables(document: str) -> dict[str, set[str]]:
    """``{command: options}`` of the reference's tables."""
    tables: dict[str, set[str]] = {}
    current = None
    for line in document.splitlines():
        heading = re.match(r"### `(affordnav[^`]*)`", line)
        if heading:
            current = heading.group(1)
            tables[current] = set()
        elif current and line.startswith("| `"):
            name = line.split("|")[1].strip().strip("`")
            tables[current] |= {o for o in OPTION.findall(name)}
    return tables


def test_every_help_option_is_documented_and_back() -> None:
    tables = _section_tables(CLI_MD.read_text(encoding="utf-8"))
    for command, parser in COMMANDS.items():
        shown = _help_options(parser)
        if not shown and command not in tables:
            continue
        assert command in tables, f"docs/cli.md has no table for `{command}`"
        assert shown == tables[command], (command, shown ^ tables[command])
    assert set(tables) <= set(COMMANDS), set(tables) - set(COMMANDS)


def test_every_option_cli_md_names_exists() -> None:
    known = set().union(*(_help_options(p) for p in COMMANDS.values())) | {"-h", "--help"}
    named = set()
    for line in CLI_MD.read_text(encoding="utf-8").splitlines():
        for code in re.findall(r"`([^`]+)`", line) if not line.startswith("    ") else [line]:
            named |= set(OPTION.findall(re.sub(r"python3? -m \w+", "", code)))
    assert named - known == set(), f"docs/cli.md names options no command has: {named - known}"


# -- command lines in code blocks -------------------------------------------------------------


def _code_lines(text: str) -> list[tuple[int, str]]:
    """``(line number, line)`` of the document's code blocks (indented or fenced, not Python),
    continuation lines joined onto their command."""
    out: list[tuple[int, str]] = []
    fence: str | None = None
    previous_blank = True
    in_indented = False
    pending: tuple[int, str] | None = None
    for number, raw in enumerate(text.splitlines(), 1):
        if raw.lstrip().startswith("```"):
            fence = None if fence is not None else raw.strip()[3:] or "text"
            continue
        if fence is not None:
            code = raw if fence not in ("python", "json", "turtle", "sparql", "xml") else None
        else:
            in_indented = raw.startswith("    ") and (in_indented or previous_blank)
            code = raw if in_indented else None
        previous_blank = not raw.strip()
        if code is None:
            continue
        if pending:
            code = pending[1] + " " + code.strip()
            number = pending[0]
            pending = None
        if code.rstrip().endswith("\\"):
            pending = (number, code.rstrip()[:-1])
            continue
        out.append((number, code.strip()))
    return out


def _commands(code: str) -> list[list[str]]:
    """The ``affordnav`` invocations of a shell line (after ``$``, between ``&&`` and ``|``)."""
    code = code.removeprefix("$ ")
    words = shlex.split(code, comments=True)
    out: list[list[str]] = []
    current: list[str] = []
    for word in [*words, "&&"]:
        if word in ("&&", "||", "|", ";"):
            if current[:1] == ["affordnav"]:
                out.append(current[1:])
            elif current[:3] in (["python", "-m", "affordnav"], ["python3", "-m", "affordnav"]):
                out.append(current[3:])
            current = []
        else:
            current.append(word)
    return out


def documented_command_lines() -> list[tuple[str, list[str], bool]]:
    """``(where, argv, is_synopsis)`` of every affordnav command line in the docs."""
    found = []
    for doc in DOCS:
        for number, code in _code_lines(doc.read_text(encoding="utf-8")):
            if not re.match(r"(\$ )?(affordnav|python3? -m affordnav) ", code):
                continue
            synopsis = bool(re.search(r"\[|…|\.\.\.|(?<!\S)\w+\|\w+", code))
            if synopsis:  # brackets and alternatives are not shell: keep the words
                code = re.sub(r"[\[\]]", " ", code)
                code = re.sub(r"\b(\w+)\|[\w|]+", r"\1", code)
            for argv in _commands(code):
                found.append((f"{doc.relative_to(ROOT)}:{number}", argv, synopsis))
    return found


COMMAND_LINES = documented_command_lines()


def test_the_docs_have_command_lines() -> None:
    where = {w.split(":")[0] for w, _, _ in COMMAND_LINES}
    assert {"README.md", "docs/cli.md", "docs/joint.md", "docs/store.md"} <= where
    assert len(COMMAND_LINES) > 40


def _command_of(argv: list[str]) -> tuple[str, list[str]]:
    """The (sub)command the words name and the words after it."""
    prefix = "affordnav"
    rest = list(argv)
    while rest and f"{prefix} {rest[0]}" in COMMANDS:
        prefix = f"{prefix} {rest.pop(0)}"
    return prefix, rest


def _parse(argv: list[str]) -> argparse.Namespace:
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()):
        try:
            return build_parser(None).parse_args(argv)
        except SystemExit as exc:
            raise AssertionError(stderr.getvalue().strip() or f"exit {exc.code}") from None


@pytest.mark.parametrize(("where", "argv", "synopsis"), COMMAND_LINES,
                         ids=[f"{w}:{' '.join(a)[:40]}" for w, a, _ in COMMAND_LINES])
def test_documented_command_line_is_accepted(where: str, argv: list[str], synopsis: bool) -> None:
    if argv in (["--help"], ["--version"]) or "--help" in argv:
        return
    if synopsis:
        command, words = _command_of(argv)
        options = _help_options(COMMANDS[command]) | {"-h", "--help"}
        named = {w.split("=")[0] for w in words if OPTION.fullmatch(w.split("=")[0])}
        assert named <= options, f"{where}: `{command}` has no {sorted(named - options)}"
        return
    args = _parse(argv)
    if args.command == "explain":  # the checks the command makes before it reads anything
        from affordnav.cli import joint

        joint.check_options(args)
        assert not (args.format == "owl" and args.output is None and args.scene
                    and args.scene.startswith("examples/")), (
            f"{where}: writes into the tracked examples/ (give -o out/...)")
    if args.command == "render":
        assert args.output or not args.scene.startswith("examples/"), (
            f"{where}: writes into the tracked examples/ (give -o out/...)")


def _script_lines() -> list[tuple[str, str, list[str]]]:
    """``(where, script, options)`` of every documented ``python benchmarks/…`` or
    ``tools/…`` command line."""
    out = []
    for doc in DOCS:
        for number, code in _code_lines(doc.read_text(encoding="utf-8")):
            if not re.match(r"(\$ )?python3? (benchmarks|tools)/", code):
                continue
            words = shlex.split(code.removeprefix("$ "), comments=True)
            if len(words) >= 2 and words[0] in ("python", "python3") and re.match(
                    r"(benchmarks|tools)/\w+\.py$", words[1]):
                options = [w.split("=")[0] for w in words[2:] if w.startswith("--")]
                out.append((f"{doc.relative_to(ROOT)}:{number}", words[1], options))
    return out


def _script_options(script: Path) -> set[str]:
    """The options a script's argparse parser declares (read from its source, not run)."""
    options = set()
    for node in ast.walk(ast.parse(script.read_text(encoding="utf-8"))):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr == "add_argument"):
            options |= {a.value for a in node.args
                        if isinstance(a, ast.Constant) and isinstance(a.value, str)
                        and a.value.startswith("-")}
    return options | {"-h", "--help"}


def test_documented_script_options_exist() -> None:
    """Each documented benchmark or tool command names only options its parser declares."""
    lines = _script_lines()
    assert lines, "no documented python benchmarks/… command found"
    for where, script, options in lines:
        path = ROOT / script
        assert path.is_file(), f"{where}: no {script}"
        declared = _script_options(path)
        assert set(options) <= declared, (
            f"{where}: {script} has no {sorted(set(options) - declared)}")


# -- the command table and the commands' one-line help ----------------------------------------


def test_the_command_table_names_every_command() -> None:
    """docs/cli.md's "| command | what it does |" table has a row for each command the parser
    has, and no other."""
    from affordnav.cli import COMMANDS as HELP

    text = CLI_MD.read_text(encoding="utf-8")
    start = text.index("| command | what it does |")
    rows = []
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        rows.append(line)
    named = {re.match(r"\| `(\w+)", row).group(1) for row in rows}  # type: ignore[union-attr]
    assert named == set(HELP), named ^ set(HELP)


def test_renders_one_line_help_names_the_formats_it_writes() -> None:
    """``affordnav --help`` said render draws "as a PNG"; it writes every format its suffix
    names (.svg, .pdf, .jpg too)."""
    from affordnav.cli import COMMANDS as HELP
    from affordnav.outputs.render import FORMATS

    assert all(fmt.upper() in HELP["render"] for fmt in set(FORMATS.values())), HELP["render"]


def test_the_suffixes_explain_refuses_are_the_documented_ones() -> None:
    """docs/cli.md said any suffix but .json and .owl gives text; `-o x.png` (and .csv, .ttl,
    ...) is refused: the list it now gives is the code's."""
    from affordnav.cli.output import FOREIGN_SUFFIXES

    text = CLI_MD.read_text(encoding="utf-8")
    sentence = re.search(r"except a suffix that names another kind of file\s*\((.*?)\)", text,
                         re.S)
    assert sentence, "docs/cli.md no longer lists the suffixes explain refuses"
    assert set(re.findall(r"`(\.\w+)`", sentence.group(1))) == set(FOREIGN_SUFFIXES)
