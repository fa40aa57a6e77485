"""mkdocs hooks (mkdocs.yml `hooks:`): the pages that come from the code are written at build
time, so that they cannot drift from it.

* `<!-- generated: configuration -->` becomes the configuration reference: every field of the
  Peg-in-Hole, Pick-Up and `[control]` configurations and of `render_options`, from the Rust types themselves
  (`bottlegym._bottlegym.config_reference()`, `bottlegym_env::config_reference`: the doc
  comments through schemars' derive, the accepted values from `validate()`, the presets' values
  from their serialisation).
* `<!-- generated: cli -->` becomes the command line's reference: `bottlegym --help` and every
  subcommand's `--help`, from the installed package (`python -m bottlegym`, the Rust CLI).

Both need the package installed (`pip install ./bindings`).
"""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from typing import Any

CONFIGURATION = "<!-- generated: configuration -->"
#: `<!-- generated: summary|actions|observations ID -->`: an environment's spaces, from the
#: environment itself (`gymnasium.make(ID)`).
SPACES = re.compile(r"<!-- generated: (summary|actions|observations) (\S+) -->")
#: `<!-- generated: docstring module:Class -->`: a class's docstring, as Markdown.
DOCSTRING = re.compile(r"<!-- generated: docstring (\S+):(\S+) -->")
CLI = "<!-- generated: cli -->"

TITLES = {
    "peg_in_hole": "Peg-in-Hole",
    "pick_up": "Pick-Up",
    "deposit": "The deposit: `[reward]` beside `[pick_up]` and `[peg_in_hole]`",
    "control": "The control loop: `[control]`",
    "render": "Rendering: `render_options`",
}
#: Documents whose values are the same in every preset: one column.
PRESET_FREE = {"render"}

_cache: dict[str, str] = {}


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    if CONFIGURATION in markdown:
        markdown = markdown.replace(CONFIGURATION, _cached("configuration", configuration_markdown))
    if CLI in markdown:
        markdown = markdown.replace(CLI, _cached("cli", cli_markdown))
    markdown = DOCSTRING.sub(lambda m: docstring_markdown(m.group(1), m.group(2)), markdown)
    return SPACES.sub(lambda m: _cached(m.group(0), lambda: spaces_markdown(m.group(1), m.group(2))), markdown)


def _cached(key: str, make: Any) -> str:
    # `mkdocs serve` rebuilds on every change: the reference only changes with the package.
    if key not in _cache:
        _cache[key] = make()
    return _cache[key]


def plain(doc: str) -> str:
    """A Rust doc comment as one line of Markdown for a table cell: rustdoc's intra-doc links
    become code, link definitions go, pipes are escaped."""
    lines = [line for line in doc.splitlines() if not re.match(r"^\s*\[`?[^\]]+`?\]:\s", line)]
    text = " ".join(line.strip() for line in lines if line.strip())
    text = re.sub(r"\[(`[^`\]]+`)\]\([^)]*\)", r"\1", text)
    text = re.sub(r"\[([^\]`]+)\]\((?:crate|Self|super)::[^)]*\)", r"\1", text)
    text = re.sub(r"\[(`[^`\]]+`)\]", r"\1", text)
    return text.replace("|", "\\|")


def cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ") if text else "—"


def code(text: str) -> str:
    return f"`{text}`" if text else "—"


def configuration_markdown() -> str:
    from bottlegym import _bottlegym

    reference = tomllib.loads(_bottlegym.config_reference())
    presets: list[str] = reference["presets"]
    out: list[str] = []
    fields = sum(len(t["fields"]) for d in reference["documents"] for t in d["tables"])
    out.append(
        f"{fields} fields in {len(reference['documents'])} configurations. Columns: the field's "
        "TOML path and type; its unit (from the name's suffix); its provenance tags (SRC sourced, "
        "DER derived, EST estimate, CAL calibrated, from its doc comment); what `validate()` "
        "accepts (its own message when the field is given NaN or an out-of-range integer, "
        "the other fields at the `paper` preset's values); its value in each preset "
        f"({', '.join(f'`{p}`' for p in presets)}; a value that differs from `v0`'s is bold, "
        "— where the preset leaves an optional field out; the renderer's settings have one default "
        "for every preset); its doc comment.\n"
    )
    for document in reference["documents"]:
        out.append(f"## {TITLES.get(document['name'], document['name'])}\n")
        out.append(f"`{document['rust_type']}`: {plain(document['description'])}\n")
        for table in document["tables"]:
            if not table["fields"]:
                continue
            heading = f"`[{table['path']}]`" if table["path"] else "Top level"
            out.append(f"### {heading}\n")
            if table["description"]:
                out.append(plain(table["description"]) + "\n")
            columns = ["default"] if document["name"] in PRESET_FREE else presets
            header = ["field", "type", "unit", "tag", "accepted", *columns, "description"]
            out.append("| " + " | ".join(header) + " |")
            out.append("|" + "---|" * len(header))
            for f in table["fields"]:
                values = []
                for i, value in enumerate(f["defaults"][: len(columns)]):
                    text = code(value)
                    if i > 0 and value != f["defaults"][0]:
                        text = f"**{text}**"
                    values.append(text.replace("|", "\\|"))
                kind = f["kind"] + (", optional" if f["optional"] else "")
                row = [
                    f"`{f['name']}`",
                    cell(kind),
                    cell(f["unit"]),
                    cell(" ".join(f["tags"])),
                    cell(f["accepted"]),
                    *values,
                    plain(f["description"]) or "—",
                ]
                out.append("| " + " | ".join(row) + " |")
            out.append("")
    return "\n".join(out)


def _help(*args: str) -> str:
    done = subprocess.run(
        [sys.executable, "-m", "bottlegym", *args, "--help"],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    return done.stdout.rstrip()


def _subcommands(help_text: str) -> list[str]:
    names: list[str] = []
    in_commands = False
    for line in help_text.splitlines():
        if line.startswith("Commands:"):
            in_commands = True
            continue
        if in_commands:
            match = re.match(r"^  (\S+)\s", line)
            if not match:
                break
            if match.group(1) != "help":
                names.append(match.group(1))
    return names


def cli_markdown() -> str:
    out: list[str] = []

    def walk(path: list[str]) -> None:
        text = _help(*path)
        title = " ".join(["bottlegym", *path])
        out.append(f"## `{title}`\n")
        out.append("```text\n" + text + "\n```\n")
        for sub in _subcommands(text):
            walk([*path, sub])

    walk([])
    return "\n".join(out)


UNITS = {"_m": "m", "_rad": "rad", "_deg": "°", "_n": "N", "_nm": "N·m", "_s": "s"}


def _unit(name: str) -> str:
    for suffix in sorted(UNITS, key=len, reverse=True):
        if name.endswith(suffix):
            return UNITS[suffix]
    return ""


def _number(value: float) -> str:
    return f"{value:.6g}"


def spaces_markdown(kind: str, env_id: str) -> str:
    import warnings

    import bottlegym  # noqa: F401  (registers the ids)
    import gymnasium as gym
    import numpy as np

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the -v0 ids' deprecation notice
        env = gym.make(env_id)
    try:
        native = env.unwrapped
        if kind == "summary":
            rows = [
                ("Action space", f"`{env.action_space}`"),
                (
                    "Observation space",
                    f"`Box({env.observation_space.shape}, {env.observation_space.dtype})`, bounds in the table below",
                ),
                ("import", f'`gymnasium.make("{env_id}")`'),
                ("Vector env", f'`gymnasium.make_vec("{env_id}", num_envs=8)` (native, Rust threads)'),
                ("Render modes", ", ".join(f"`{m}`" for m in native.metadata["render_modes"])),
            ]
            return "\n".join(["| | |", "|---|---|", *(f"| {k} | {v} |" for k, v in rows)]) + "\n"
        if kind == "actions":
            names = native.action_names
            low = native.to_physical(-np.ones(len(names)))
            high = native.to_physical(np.ones(len(names)))
            out = ["| Num | Action | Unit | Normalized | Physical min | Physical max |", "|---|---|---|---|---|---|"]
            for i, name in enumerate(names):
                out.append(
                    f"| {i} | `{name}` | {_unit(name) or '—'} | [-1, 1] | {_number(low[i])} | {_number(high[i])} |"
                )
            return "\n".join(out) + "\n"
        names = native.observation_names
        space = env.observation_space
        out = ["| Num | Observation | Unit | Min | Max |", "|---|---|---|---|---|"]
        for i, name in enumerate(names):
            out.append(
                f"| {i} | `{name}` | {_unit(name) or '—'} | {_number(space.low[i])} | {_number(space.high[i])} |"
            )
        return "\n".join(out) + "\n"
    finally:
        env.close()


def docstring_markdown(module: str, name: str) -> str:
    """The docstring of ``module.name`` (written as Markdown with ``## Section`` headings), its
    first line dropped (the page has its own title) and its doctest shown as code."""
    import importlib
    import inspect

    doc = inspect.getdoc(getattr(importlib.import_module(module), name)) or ""
    out: list[str] = []
    in_doctest = False
    for line in doc.splitlines()[1:]:
        starts = line.startswith((">>>", "..."))
        if starts and not in_doctest:
            out.append("```pycon")
            in_doctest = True
        elif in_doctest and not line.strip():
            out.append("```")
            in_doctest = False
        out.append(line)
    if in_doctest:
        out.append("```")
    return "\n".join(out).strip() + "\n"
