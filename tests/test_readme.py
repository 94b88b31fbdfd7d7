"""Every command in the README's bash blocks runs as written.

The README is the front door: a command that cannot run as written (a literal ellipsis, a
spec file that does not exist, a folder no earlier command makes) fails here.  The quick
checks run for real in a scratch folder; the long runs are checked without running them:
their arguments parse with the command's own parser, every flag they name is one the
command documents in its ``--help``, every input file exists in the checkout and every
input folder is made by an earlier README command (``--out``).
"""

from __future__ import annotations

import ast
import contextlib
import importlib
import inspect
import io
import json
import re
import shlex
import tomllib
from pathlib import Path

import pytest

import annulus.cli

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

#: Commands that take a few seconds: run for real (in-process, in a scratch folder).
RUN_FOR_REAL = (
    "annulus model --w 1 --m 25 --delta 0.2",
    "annulus validate cylinder --nu 0 --json",
    "annulus validate plate --bending dkt --bc clamped --n 16 --json",
)
#: The test command CI runs; it must stay exactly this.
TEST_COMMAND = "pip install -e '.[test]' && python -m pytest -q"
#: Options whose value is a folder or file the command writes, not one it reads.
OUTPUT_OPTIONS = {"--out", "--plot", "--states"}


def bash_blocks(text: str) -> list[str]:
    """The contents of the ```bash fences."""
    return re.findall(r"^```bash\n(.*?)^```", text, flags=re.S | re.M)


def commands(text: str) -> list[str]:
    """One line per command: continuations joined, comments dropped, ``&&`` split."""
    out = []
    for block in bash_blocks(text):
        for line in block.replace("\\\n", " ").splitlines():
            words = shlex.split(line, comments=True)
            while words:
                end = words.index("&&") if "&&" in words else len(words)
                out.append(shlex.join(words[:end]))
                words = words[end + 1:]
    return out


ALL = commands(README.read_text())


def _split(command: str) -> list[str]:
    return shlex.split(command)


def _outputs_before(index: int) -> set[Path]:
    """Folders and files written by the README commands before ``ALL[index]``."""
    made = set()
    for command in ALL[:index]:
        words = _split(command)
        for flag, value in zip(words, words[1:], strict=False):
            if flag in OUTPUT_OPTIONS:
                made.add(Path(value))
    return made


def _inputs(words: list[str]) -> list[str]:
    """Arguments that name a file or folder the command reads."""
    found = []
    for i, word in enumerate(words):
        if word.startswith("-") or (i and words[i - 1] in OUTPUT_OPTIONS):
            continue
        if "/" in word or word.endswith((".toml", ".json", ".npz")):
            found.append(word)
    return found


def _check_inputs(index: int, words: list[str]) -> None:
    made = _outputs_before(index)
    for name in _inputs(words):
        assert (ROOT / name).exists() or Path(name) in made, (
            f"{ALL[index]!r} reads {name}, which is neither in the checkout nor written by an "
            "earlier README command")


def _help_text(call, argv: list[str]) -> str:
    """The help that ``call(argv + ['--help'])`` prints; fails if the arguments do not parse.

    ``--help`` comes last, so every argument before it is converted and checked by the
    parser (a bad value or choice is an error, exit 2) before the help exits with 0.
    """
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()) as err:
        with pytest.raises(SystemExit) as stop:
            code = call([*argv, "--help"])
            raise AssertionError(f"{argv} did not reach --help: exit {code}, {err.getvalue()}")
    assert stop.value.code == 0, f"{argv}: {err.getvalue()}"
    return out.getvalue()


def _flags_documented(argv: list[str], help_text: str) -> None:
    for word in argv:
        if word.startswith("--"):
            flag = word.split("=", 1)[0]
            assert re.search(rf"{re.escape(flag)}\b", help_text), f"{flag} is not an option"


def test_the_readme_has_commands_and_the_ci_test_command():
    text = README.read_text()
    assert TEST_COMMAND in text
    assert len(ALL) > 20
    for command in RUN_FOR_REAL:
        assert command in ALL, command


@pytest.mark.parametrize("index", range(len(ALL)), ids=ALL)
def test_readme_command_parses(index):
    command = ALL[index]
    words = _split(command)
    assert "..." not in command and "…" not in command, "a placeholder is not a command"
    _check_inputs(index, words)
    if words[0] == "annulus":
        argv = words[1:]
        help_text = _help_text(annulus.cli.main, argv)
        _flags_documented(argv, help_text)
        build = getattr(annulus.cli, "build_parser", None)
        if build is not None:  # the full parse: required arguments, no unknown options
            build().parse_args(argv)
        for name in (w for w in argv if w.endswith(".toml")):  # an input file reads as one
            if argv[0] == "sweep":
                from annulus.sweep import load_spec

                assert load_spec(ROOT / name)
            else:
                from annulus.scenes import load_scene

                load_scene(ROOT / name)
    elif words[:2] == ["python", "-m"] and words[2].startswith("validation."):
        module = importlib.import_module(words[2])
        argv = words[3:]
        if argv:
            main = module.main
            assert inspect.signature(main).parameters, f"{words[2]}.main takes no arguments"
            _flags_documented(argv, _help_text(main, argv))
    elif words[:3] == ["pip", "install", "-e"]:
        extras = re.fullmatch(r"\.(?:\[([\w,]+)\])?", words[3])
        assert extras, words[3]
        declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
        for extra in filter(None, (extras.group(1) or "").split(",")):
            assert extra in declared["optional-dependencies"], extra
    elif words == ["python", "-m", "pytest", "-q"]:
        assert (ROOT / "tests").is_dir()
    elif words == ["mkdocs", "build"]:
        assert (ROOT / "mkdocs.yml").is_file()  # built strictly by tests/test_docs.py
    else:
        raise AssertionError(f"no check for {command!r}")


@pytest.mark.parametrize("command", RUN_FOR_REAL)
def test_quick_readme_command_runs(command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code = annulus.cli.main(_split(command)[1:])
    out = capsys.readouterr()
    assert code == 0, out.err
    assert out.out.strip()
    if "--json" in command:
        json.loads(out.out)
    assert not any(tmp_path.iterdir()), "a check writes nothing"


def test_the_python_example_is_short_and_its_names_exist():
    """The README's Python block has at most 15 lines, compiles, and imports only real names.

    Running it takes about 10 s (a small sector to Delta = 0.1), which
    ``tests/test_tutorials.py`` spends on the same steps; here every imported name and every
    attribute it calls on a module must exist, so a renamed function fails.
    """
    (block,) = re.findall(r"^```python\n(.*?)^```", README.read_text(), flags=re.S | re.M)
    assert len(block.strip().splitlines()) <= 15
    tree = ast.parse(block)
    modules = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            module = importlib.import_module(node.module)
            for alias in node.names:
                assert hasattr(module, alias.name), f"{node.module}.{alias.name}"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                modules[alias.asname or alias.name] = importlib.import_module(alias.name)
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in modules):
            assert hasattr(modules[node.value.id], node.attr), f"{node.value.id}.{node.attr}"
