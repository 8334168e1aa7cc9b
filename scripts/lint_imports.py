"""Check the layers with import-linter: ``python scripts/lint_imports.py`` (exit 0 when the
contract in pyproject.toml is kept).

``envs/``, ``agents/``, ``apps/`` and ``configs/`` are subpackages of ``arm6r_gym`` only through
``package-dir``, which import-linter does not follow (it walks the root package's folder), so
the files are staged in a temporary folder laid out as they install, and the contract is
checked there. ``--inject MODULE:LINE`` appends a line to a staged module first (the test
uses it to show that an upward import breaks the contract).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SUBPACKAGES = ("envs", "agents", "apps", "configs")


def stage(dest: Path) -> Path:
    """Copy the package into ``dest`` as it installs; returns ``dest``."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "arm6r_gym", dest / "arm6r_gym", ignore=ignore)
    for name in SUBPACKAGES:
        shutil.copytree(ROOT / name, dest / "arm6r_gym" / name, ignore=ignore)
    shutil.copy(ROOT / "pyproject.toml", dest / "pyproject.toml")
    return dest


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inject", action="append", default=[], metavar="MODULE:LINE")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="arm6r_layers_") as tmp:
        staged = stage(Path(tmp))
        for item in args.inject:
            module, line = item.split(":", 1)
            path = staged.joinpath(*module.split("."))
            path = path / "__init__.py" if path.is_dir() else path.with_suffix(".py")
            path.write_text(path.read_text() + "\n" + line + "\n")
        env = {**os.environ, "PYTHONPATH": str(staged)}
        lint = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or "lint-imports"
        return subprocess.run([lint, str(staged / "pyproject.toml"), "--no-cache"],
                              cwd=staged, env=env).returncode


if __name__ == "__main__":
    sys.exit(main())
