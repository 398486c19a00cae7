"""Every command the README shows works verbatim from a new shell (no virtualenv on the PATH) in
a copy of the repository holding the demo's outputs: cheap ones for real, long ones in a
dry-run form (``make -n``, Hydra's ``--cfg job``, ``--help``). A README command that none of
the rules below covers fails the test, so the README cannot drift from the code unnoticed.

The README's two commands, ``make demo`` and ``make test``, are what ``.ci/run`` runs; the demo's
outputs, a second ``make demo`` and the long DVC targets for real (``make repro``, ``make exp``,
``make shared``, ``make dvc``) are run in ``tests/test_dvc_pipeline.py``."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from tests.conftest import ROOT
from tests.workspace import clone, demo_copy, run

pytestmark = pytest.mark.slow

FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def readme_blocks(text: str) -> list[tuple[str, str]]:
    """(language, body) of every fenced code block, nested ones (in list items) included."""
    dedented = "\n".join(line[2:] if line.startswith("  ") else line for line in text.splitlines()) + "\n"
    blocks = [(m.group(1), m.group(2)) for m in FENCE.finditer(text + "\n")]
    seen = {b for _, b in blocks}
    return blocks + [(m.group(1), m.group(2)) for m in FENCE.finditer(dedented) if m.group(2) not in seen]


def shell_commands(text: str) -> list[str]:
    """The commands of the README's bash blocks: one per line, trailing comments kept (bash
    ignores them), continuation lines joined."""
    commands = []
    for language, body in readme_blocks(text):
        if language not in ("bash", "sh", "shell"):
            continue
        for line in body.replace("\\\n", " ").splitlines():
            if line.strip() and not line.strip().startswith("#"):
                commands.append(line.strip())
    return commands


#: Commands written inline in the README's prose (a tool name first, in backquotes).
INLINE = re.compile(r"`((?:\.venv/bin/)?(?:python|python3|dvc|pip) [^`]*)`")


def inline_commands(text: str) -> list[str]:
    """Inline commands outside the fenced blocks (those are :func:`shell_commands`)."""
    return [m.group(1) for m in INLINE.finditer(FENCE.sub("", text + "\n"))]


def inline_form(command: str) -> str | None:
    """The check of an inline command: a benchmark's own ``--help`` (its options are then looked
    up in it), otherwise the rule of a block command."""
    words = shlex.split(command)
    if words[:3] == [".venv/bin/python", "-m", "pipeline.bench"] and len(words) > 3:
        return shlex.join([*words[:4], "--help"])
    if words[:3] == [".venv/bin/pip", "install", "-e"] and len(words) == 4:  # an extra of ours
        extras = re.fullmatch(r"\.\[(\w+)\]", words[3])
        if extras and f"\n{extras.group(1)} = [" in (ROOT / "pyproject.toml").read_text():
            return ".venv/bin/pip --version"
    return dry_form(command)


def python_snippets(text: str) -> list[str]:
    return [body for language, body in readme_blocks(text) if language == "python"]


def _strip_comment(command: str) -> str:
    return re.sub(r"\s+#.*$", "", command)


def _first_values(args: list[str]) -> list[str]:
    """Hydra sweep overrides reduced to their first value (``k=a,b,c`` -> ``k=a``)."""
    out = []
    for arg in args:
        key, eq, value = arg.partition("=")
        out.append(f"{key}={value.split(',')[0]}" if eq and "," in value and not value.startswith("[") else arg)
    return out


#: ``make dvc ARGS="..."`` subcommands that only read, run for real.
READ_ONLY_DVC = (("exp", "show"), ("metrics", "show"), ("params", "diff"), ("status",), ("dag",))


def dry_form(command: str) -> str | None:
    """The form in which a README command is checked (``None``: no rule covers it)."""
    command = _strip_comment(command)
    words = shlex.split(command)
    if command in ("make demo", "make test"):
        return f"make -n {words[1]}"  # run for real by .ci/run; here: the targets exist and parse
    if words[:1] == ["make"] and len(words) > 1:
        if words[1] in ("shared", "exp", "repro", "queue"):
            return f"make -n {command[len('make '):]}"  # run for real in test_dvc_pipeline.py
        dvc_args = [w.split("=", 1)[1].split() for w in words[2:] if w.startswith("ARGS=")]
        if words[1] == "dvc" and dvc_args and any(tuple(dvc_args[0][:len(r)]) == r for r in READ_ONLY_DVC):
            return command
        return None
    if len(words) > 2 and words[:2] == [".venv/bin/python", "-m"]:
        module, args = words[2], words[3:]
        if any("<" in a for a in args):  # placeholders a user fills in
            return f".venv/bin/python -m {module} --help"
        if module in HYDRA_STAGES:
            args = [a for a in args if a not in ("-m", "--multirun")]
            return shlex.join([".venv/bin/python", "-m", module, *_first_values(args), "--cfg", "job"])
        if module in CHEAP_COMMANDS:
            return command
        if module.startswith(("stages.", "pipeline.")):
            return f".venv/bin/python -m {module} --help"
    return None


#: Stage entry points that take Hydra overrides (``--cfg job`` composes and prints, runs nothing).
HYDRA_STAGES = {f"stages.{p.stem}" for p in (ROOT / "stages").glob("*.py")
                if "@hydra.main" in p.read_text()}
#: Commands cheap enough to run for real on the demo's outputs.
CHEAP_COMMANDS = {"stages.compose", "stages.export_mcap", "stages.export", "stages.check_skeleton"}


def test_every_shell_command_has_a_rule_and_the_two_commands_are_what_ci_runs():
    text = (ROOT / "README.md").read_text()
    commands = shell_commands(text)
    assert len(commands) >= 8
    uncovered = [c for c in commands if dry_form(c) is None]
    assert uncovered == [], f"README commands no rule checks (add one in tests/test_readme.py): {uncovered}"
    two = re.search(r"## Two commands\n+```bash\n(.*?)```", text, re.S)
    assert two is not None and [_strip_comment(c) for c in shell_commands(f"```bash\n{two.group(1)}```")] == \
        ["make demo", "make test"]
    ci = [re.sub(r"^time\s+", "", line.strip()) for line in (ROOT / ".ci" / "run").read_text().splitlines()
          if re.match(r"^(time\s+)?make\b", line.strip())]
    assert ci == ["make demo", "make test"]


@pytest.fixture(scope="module")
def repo(tmp_path_factory):
    demo, env = demo_copy(tmp_path_factory)
    return clone(tmp_path_factory, demo, "readme"), env


def test_every_shell_command_runs_from_a_new_shell(repo):
    copy, env = repo
    for form in dict.fromkeys(dry_form(c) for c in shell_commands((ROOT / "README.md").read_text())):
        out = run(form, copy, env)
        if form.startswith("make -n") and form.split()[2] != "test":
            assert "dvc " in out, (form, out[-2000:])  # the target expands to its DVC command


def test_every_python_snippet_runs_on_the_demo_outputs(repo):
    copy, env = repo
    snippets = python_snippets((ROOT / "README.md").read_text())
    assert len(snippets) >= 2
    for i, code in enumerate(snippets):
        path = Path(copy) / f"readme_snippet_{i}.py"
        path.write_text(code)
        run(f".venv/bin/python {path.name}", copy, env)


def test_every_inline_command_runs_from_a_new_shell(repo):
    """Commands in the prose (the benchmarks, one-off tools) name the virtualenv's python, since
    a new shell has none on its PATH, and each is checked: a benchmark's options must be in its
    ``--help``."""
    copy, env = repo
    commands = inline_commands((ROOT / "README.md").read_text())
    assert sum("pipeline.bench" in c for c in commands) >= 6
    bare = [c for c in commands if not c.startswith(".venv/bin/")]
    assert bare == [], f"README commands a new shell cannot run (no virtualenv on its PATH): {bare}"
    uncovered = [c for c in commands if inline_form(c) is None]
    assert uncovered == [], f"README commands no rule checks (add one in tests/test_readme.py): {uncovered}"
    outputs: dict[str, str] = {}  # a form several commands share (a benchmark's --help) runs once
    for command in commands:
        words = shlex.split(command)
        # ``bench compare ... -- NAME ...`` runs the benchmark NAME: its options are NAME's
        nested = words.index("--") if "--" in words and words[:3] == [".venv/bin/python", "-m", "pipeline.bench"] else None
        parts = [words] if nested is None else [words[:nested], words[:3] + words[nested + 1:]]
        for part in parts:
            form = inline_form(shlex.join(part))
            assert form is not None, command
            if form not in outputs:
                outputs[form] = run(form, copy, env)
            out = outputs[form]
            options = [w.split("=")[0] for w in part if w.startswith("--")]
            assert all(o in out for o in options), (command, out[-2000:])
