"""Sphinx configuration of the arm6r-gym documentation site.

Sphinx with furo, MyST Markdown pages and autodoc, as Gymnasium's and Stable-Baselines3's sites
are: the Python RL ecosystem documents itself with Sphinx, and autodoc reads the docstrings.

Build: ``sphinx-build -W --keep-going -b html docs docs/_build/html``. Before the build,
:func:`write_generated` writes ``docs/_generated/*.md`` (git-ignored) from the code: the
observation table, each action mode's ``TABLE``, the environment id table and the make-time
keywords (from the settings dataclasses' field docs), so the environment pages cannot drift
from what the envs do.
"""

from __future__ import annotations

import re
from pathlib import Path

# The package must be installed (pip install -e ".[docs]"): envs/, agents/ and apps/ become
# arm6r_gym's subpackages only through the install's package-dir mapping.
DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"

project = "arm6r-gym"
author = "the arm6r-gym developers"
copyright = "the arm6r-gym developers, MIT licence"
try:
    from arm6r_gym import __version__ as release
except Exception:  # noqa: BLE001 - the docs still build, with the version unknown
    release = "unknown"
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "sphinx.ext.mathjax",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
# `x` in a docstring is code, as in Markdown (reST's default would set it as a citation)
default_role = "code"
exclude_patterns = ["_build", "_generated", "Thumbs.db", ".DS_Store"]

# MyST: $...$ and $$...$$ math, ::: fences, and an anchor on every heading down to ###, so
# that `page.md#heading-slug` links work (the slug: lowercase, punctuation dropped, spaces
# to hyphens, as GitHub makes them).
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

html_theme = "furo"
html_title = "arm6r-gym"
# The figures live in docs/ itself (the scripts write them there); pages embed them by name.

autodoc_member_order = "bysource"
autodoc_typehints = "description"
# Members without a docstring of their own (e.g. Gymnasium's reset/step) are left out rather
# than shown with the docstring of the class they override.
autodoc_inherit_docstrings = False
# Every name is documented once, in the module that defines it (a package's __all__ re-exports
# would describe it twice): members are what a module defines, not its __all__.
autodoc_default_options = {"members": True, "show-inheritance": True, "ignore-module-all": True}
napoleon_google_docstring = False
napoleon_numpy_docstring = True


# ----------------------------------------------------------------------------- generated


def generated_pages() -> dict[str, str]:
    """File name under ``docs/_generated/`` -> Markdown text, all from the code."""
    from arm6r_gym.envs import observation
    from arm6r_gym.envs.actions import ACTION_MODES

    pages = {"observation.md": observation.markdown_table()}
    for name, mode in ACTION_MODES.items():
        pages[f"action_{name}.md"] = mode.TABLE
    from arm6r_gym.envs import randomize, settings
    from arm6r_gym.envs.core import task_class
    from arm6r_gym.envs.observation import ROBOT_FIELDS, ObservationTable
    from arm6r_gym.envs.registry import TASKS, markdown_id_table

    pages["randomize_factors.md"] = randomize.markdown_table()
    pages["arguments.md"] = settings.markdown_table()
    from arm6r_gym.envs.actions import EEDelta, JointDelta, ViaPoint, ViaSequence, noise_table

    pages["action_noise.md"] = noise_table({
        "ViaPoint": ViaPoint(variable_duration=True), "ViaPoint (`frame=\"hand\"`)": ViaPoint(frame="hand"),
        "ViaPoint (`orientation=\"full\"`)": ViaPoint(orientation="full"),
        "ViaSequence (`place_points=M`)": ViaSequence(place_points=1), "EEDelta": EEDelta(),
        "JointDelta": JointDelta()})
    pages["ids.md"] = markdown_id_table()
    for task in TASKS:
        pages[f"ids_{task}.md"] = markdown_id_table(task)
        fields = ROBOT_FIELDS + tuple(task_class(task).obs_fields)
        pages[f"observation_{task}.md"] = ObservationTable(fields).markdown()
    return pages


def write_generated(folder: Path = GENERATED) -> list[Path]:
    """Write :func:`generated_pages` into ``folder`` (only files whose text changed, so an
    incremental build does not re-read every page)."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in generated_pages().items():
        path = folder / name
        text = text.rstrip() + "\n"
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
        written.append(path)
    return written


# ------------------------------------------------------------------- Markdown docstrings
#
# Some docstrings are Markdown in places, as Gymnasium's env docstrings are: "## Section"
# headings and pipe tables (the env's docstring quotes the generated tables). autodoc reads
# docstrings as reStructuredText, where a "|" starts a substitution; this hook turns the
# headings into rubrics and the tables into list-tables before they are parsed.

_HEADING = re.compile(r"^(\s*)#{2,4} (.+?)\s*$")
_TABLE_RULE = re.compile(r"^\s*\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?\s*$")


def _cells(line: str) -> list[str]:
    line = line.strip()
    if line.startswith("|"):
        line = line[1:]
    if line.endswith("|") and not line.endswith("\\|"):
        line = line[:-1]
    return [_inline(c.strip()) for c in re.split(r"(?<!\\)\|", line)]


def _inline(text: str) -> str:
    """Markdown inline code `x` -> reST ``x`` (leaves ``x`` and :role:`x` alone)."""
    return re.sub(r"(?<![`:\w])`([^`]+)`(?!`)", r"``\1``", text).replace("\\|", "|")


def _escape_pipes(line: str) -> str:
    """A "|" outside inline literals is text, not the start of a substitution."""
    parts = re.split(r"(``.+?``)", line)
    return "".join(p if p.startswith("``") else re.sub(r"(?<!\\)\|", r"\\|", p) for p in parts)


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def _block(lines: list[str], i: int, base: int) -> int:
    """The index after the indented block (blank lines included) that starts at ``i``."""
    while i < len(lines) and (not lines[i].strip() or _indent(lines[i]) > base):
        i += 1
    return i


def _list_table(lines: list[str], i: int) -> tuple[list[str], int]:
    """The pipe table that starts at ``i`` as a reST list-table, and the index after it."""
    indent = lines[i][: _indent(lines[i])]
    rows = [_cells(lines[i])]
    i += 2
    while i < len(lines) and lines[i].lstrip().startswith("|"):
        rows.append(_cells(lines[i]))
        i += 1
    width = len(rows[0])
    out = [f"{indent}.. list-table::", f"{indent}   :header-rows: 1", ""]
    for row in rows:
        row = (row + [""] * width)[:width]
        out.append(f"{indent}   * - {row[0] or ' '}")
        out += [f"{indent}     - {cell or ' '}" for cell in row[1:]]
    return out + [""], i


def _code_block_after(out: list[str], line: str) -> str | None:
    """The paragraph line an indented block follows (Markdown's code block), or None."""
    if not line.strip() or not out or out[-1].strip():
        return None
    prev = next((p for p in reversed(out) if p.strip()), None)
    if prev is None or _indent(line) < _indent(prev) + 4 or re.match(r"\s*([-*+] |\d+[.)] |:)", prev):
        return None
    return prev


def markdown_to_rest(lines: list[str]) -> list[str]:
    """The docstring's lines with Markdown made reStructuredText: "## Heading" -> a rubric, a
    pipe table -> a list-table, an indented block after a paragraph (Markdown's code block)
    -> a literal block. reST literal blocks (after "::"), directives' bodies and doctests
    pass through unchanged."""
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        blank = [""] if out and out[-1].strip() else []
        if stripped.endswith("::") or stripped.startswith(".. "):
            # reST already reads what follows literally, or it is a directive's body
            end = _block(lines, i + 1, _indent(line))
            out += lines[i:end]
            i = end
        elif stripped.startswith(">>>"):
            end = i
            while end < len(lines) and lines[end].strip():
                end += 1
            out += lines[i:end]
            i = end
        elif _HEADING.match(line):
            head = _HEADING.match(line)
            out += blank + [f"{head.group(1)}.. rubric:: {head.group(2)}", ""]
            i += 1
        elif stripped.startswith("|") and i + 1 < len(lines) and _TABLE_RULE.match(lines[i + 1]):
            table, i = _list_table(lines, i)
            out += blank + table
        elif (prev := _code_block_after(out, line)) is not None:
            # Markdown's indented code block: reST would read a block quote
            end = _block(lines, i, _indent(prev))
            out += [prev[: _indent(prev)] + "::", ""] + lines[i:end]
            i = end
        else:
            out.append(_escape_pipes(line) if "|" in line else line)
            i += 1
    return out


def _process_docstring(app, what, name, obj, options, lines):
    lines[:] = markdown_to_rest(list(lines))


def setup(app):
    write_generated()
    app.connect("autodoc-process-docstring", _process_docstring)
    return {"parallel_read_safe": True}
