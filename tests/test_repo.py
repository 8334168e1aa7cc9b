"""The repository keeps its promises: the README's test command is what CI runs."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands():
    text = (ROOT / "README.md").read_text()
    block = text.split("```bash", 1)[1].split("```", 1)[0]
    return [line for line in block.splitlines() if line and not line.startswith("#")]


def test_readme_opens_with_two_commands_and_ci_runs_the_test_one():
    main, tests = _readme_commands()
    assert "pip install -e ." in main and "arm6r eval" in main
    assert "pytest" in tests
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert tests in ci, ".ci/run must run exactly the README's test command"


def test_figures_the_readme_embeds_are_regenerated_by_a_script():
    text = (ROOT / "README.md").read_text()
    script = (ROOT / "scripts" / "reproduce_results.sh").read_text()
    for ref in ("docs/ball_grasp_quintic.gif", "docs/joint3_cubic_vs_quintic.png", "docs/gui.png"):
        if ref in text:
            assert ref in script, f"{ref} is in the README but no script makes it"
