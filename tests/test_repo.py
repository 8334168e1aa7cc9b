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


def test_the_study_table_is_the_kept_unseen_evaluations():
    """`scripts/results_table.py --study study` (the README's study table) against the kept
    JSON files it reads, recomputed here: per configuration the mean unseen success over the
    seeds evaluated so far, each seed's figure, and "not run yet" where none is."""
    import json
    import subprocess
    import sys

    import numpy as np

    folder = ROOT / "results" / "sweeps" / "study"
    study = json.loads((folder / "study.json").read_text())
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "results_table.py"), "--study", "study"],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    rows = {line.split(" | ")[0].lstrip("| "): line for line in out[2:]}
    assert len(rows) == len(study["configurations"])
    for c in study["configurations"]:
        label = c["env_id"].replace("Arm6RBallGrasp", "").replace("-v0", "")
        label = f"SAC, {label}" if "Dense" in label else f"SAC + HER, {label}"
        files = [folder / "eval_unseen" / f"sac_{c['env_id']}_s{seed}_model.json" for seed in c["seeds"]]
        success = [json.loads(f.read_text())["success_rate"] for f in files if f.exists()]
        cells = rows[label].split(" | ")
        if not success:
            assert "not run yet" in rows[label]
            continue
        assert cells[1] == f"{len(success)} of {len(c['seeds'])}"
        assert cells[2].startswith(f"{100 * np.mean(success):.0f}%")
        assert cells[3] == ", ".join(f"{100 * s:.0f}%" for s in success)


def test_the_sweep_tables_are_the_kept_unseen_evaluations():
    """`scripts/results_table.py --sweep NAME` (the README's per-seed tables) against the
    kept JSON files: every seed of every configuration has a row, and its unseen cell is
    that seed's final model's success and 95% interval as `arm6r eval` wrote them, and where
    the checkpoint after 10,000 decisions was evaluated, its success."""
    import json
    import subprocess
    import sys

    for name in ("viapoint_reliable", "viapoint_demos300"):
        folder = ROOT / "results" / "sweeps" / name
        study = json.loads((folder / "study.json").read_text())
        out = subprocess.run([sys.executable, str(ROOT / "scripts" / "results_table.py"), "--sweep", name],
                             capture_output=True, text=True, check=True).stdout.splitlines()[2:]
        seeds = [(c["env_id"], seed) for c in study["configurations"] for seed in c["per_seed"]]
        assert len(out) == len(seeds) == 10, name
        for line, (env_id, seed) in zip(out, seeds):
            cells = line.strip("| ").split(" | ")
            assert cells[1] == str(seed) and env_id.replace("Arm6RBallGrasp", "").replace("-v0", "") in cells[0]
            u = json.loads((folder / "eval_unseen" / f"sac_{env_id}_s{seed}_model.json").read_text())
            lo, hi = u["success_ci95"]
            assert cells[5] == f"{100 * u['success_rate']:.0f}% ({100 * lo:.0f}–{100 * hi:.0f})", (name, line)
            early = folder / "eval_unseen" / f"sac_{env_id}_s{seed}_checkpoints_model_10000_steps.json"
            if early.exists():              # the 10,000-decision checkpoint's column
                assert cells[8].startswith(f"{100 * json.loads(early.read_text())['success_rate']:.0f}% ("), line
            else:
                assert len(cells) == 8, line
