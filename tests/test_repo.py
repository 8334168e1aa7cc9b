"""The repository keeps its promises: the README's test command is what CI runs, the README
stays a short start page, and the results the documentation shows are what the scripts wrote."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS_PAGE = ROOT / "docs" / "results.md"


def _readme_commands():
    text = (ROOT / "README.md").read_text()
    block = text.split("```bash", 1)[1].split("```", 1)[0]
    return [line for line in block.splitlines() if line and not line.startswith("#")]


def _includes(page: Path) -> list[Path]:
    """The files a docs page pulls in with MyST's ``{include}``."""
    return [(page.parent / t).resolve() for t in re.findall(r"^```\{include\}\s+(\S+)", page.read_text(), flags=re.M)]


def test_readme_opens_with_two_commands_and_ci_runs_the_test_one():
    main, tests = _readme_commands()
    # the main job evaluates the published SB3 models, so it installs the train extra
    assert re.search(r'pip install -e "\.\[[\w,]*\btrain\b[\w,]*\]"', main), main
    assert "arm6r eval" in main and "models/sac_viapoint_dense.zip" in main and "models/sac_her_viapoint.zip" in main
    assert "pytest" in tests
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert tests in ci, ".ci/run must run exactly the README's test command"
    # the getting-started page repeats both commands exactly
    started = (ROOT / "docs" / "getting-started.md").read_text().splitlines()
    assert main in started and tests in started, "docs/getting-started.md must show the README's two commands"


def test_readme_is_a_short_start_page():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150, "the README is a start page; details go to docs/"
    assert "![" in text and "docs/ball_grasp_quintic.gif" in text


def test_readme_tables_name_every_task_and_mode_of_the_registry():
    from arm6r_gym import ENV_IDS
    from arm6r_gym.envs.registry import MODES, REWARDS, TASKS

    text = (ROOT / "README.md").read_text()
    tasks = set(re.findall(r"^\| `(\w+)` \| [^|]+ \| \[[^]]+\]\(docs/environments/[\w-]+\.md\) \|$", text, flags=re.M))
    modes = set(re.findall(r"^\| `(\w+)` \| [^|]+ \| [^|]+ \|$", text, flags=re.M)) - tasks
    assert tasks == set(TASKS) and modes == set(MODES)
    assert "`Arm6RBall{Task}{Mode}-v0`" in text and "`Arm6RBall{Task}{Mode}Dense-v0`" in text
    assert f"{len(ENV_IDS) // len(REWARDS)} pairs" in text
    assert ENV_IDS == [f"Arm6RBall{t}{m}{s}-v0" for t in TASKS for m in MODES for s in REWARDS]


def test_figures_the_docs_embed_are_regenerated_by_a_script():
    """Every figure the README or a docs page embeds is written by a script in scripts/ (by its
    path, or as docs/$name.png of a sweep in configs/sweeps/ by the script that runs it); the
    source's figures and the GUI screenshot by scripts/reproduce_results.sh."""
    scripts = {p: p.read_text() for p in (ROOT / "scripts").iterdir() if p.suffix in (".sh", ".py")}
    reproduce = scripts[ROOT / "scripts" / "reproduce_results.sh"]
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    embedded = set()
    for page in pages:
        if "_build" in page.parts or "_generated" in page.parts:
            continue
        for target in re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", page.read_text()):
            path = (page.parent / target).resolve()
            assert path.exists(), f"{page.name} embeds {target}, which does not exist"
            embedded.add(path.relative_to(ROOT).as_posix())
    results = RESULTS_PAGE.read_text()
    shown = ("docs/joint3_cubic_vs_quintic.png", "docs/gui.png", "docs/study_curves.png", "docs/viapoint_demos300.png")
    for ref in shown:
        assert ref in embedded, f"{ref} is no longer embedded in the docs"
        assert Path(ref).name in results, f"docs/results.md must show {ref}"
    for ref in sorted(embedded):
        if ref in ("docs/ball_grasp_quintic.gif", "docs/joint3_cubic_vs_quintic.png", "docs/gui.png"):
            assert ref in reproduce, f"{ref} is embedded but scripts/reproduce_results.sh does not make it"
            continue
        stem = Path(ref).stem               # docs/$name.png of a sweep the script names
        by_template = (ROOT / "configs" / "sweeps" / f"{stem}.yml").exists() and any(
            ("docs/$name.png" in s or "docs/${name}.png" in s) and stem in s for s in scripts.values())
        assert by_template or any(ref in s for s in scripts.values()), f"{ref} is embedded but no script makes it"


def test_the_results_page_shows_the_tables_the_scripts_wrote():
    """docs/results.md includes the tables the scripts write under results/ (so the page and
    the files cannot differ), and says which script regenerates each."""
    included = {p.relative_to(ROOT).as_posix() for p in _includes(RESULTS_PAGE)}
    text = RESULTS_PAGE.read_text()
    for table, script in (("results/bench.md", "scripts/reproduce_results.sh"),
                          ("results/compare_planners.md", "scripts/reproduce_results.sh"),
                          ("results/pipeline_levers.md", "benchmarks/pipeline_levers.py"),
                          ("results/bench_compare.md", "benchmarks/bench_compare.sh"),
                          ("results/fast_physics/table.md", "scripts/fast_physics_check.sh"),
                          ("results/sweeps/study/table.md", "scripts/study.sh"),
                          ("results/sweeps/viapoint_demos300/table.md", "scripts/train_viapoint_reliable.sh"),
                          ("results/sweeps/viapoint_reliable/table.md", "scripts/train_viapoint_reliable.sh")):
        assert (ROOT / table).exists(), table
        assert table in included, f"docs/results.md must include {table}"
        assert script in text, f"docs/results.md must say that {script} regenerates {table}"
        assert (ROOT / script).exists(), script


def _results_table(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, str(ROOT / "scripts" / "results_table.py"), *args],
                          capture_output=True, text=True, check=True).stdout


def test_the_study_table_is_the_kept_unseen_evaluations():
    """`scripts/results_table.py --study study` (the study table of docs/results.md, kept as
    results/sweeps/study/table.md and included there) against the kept JSON files it reads,
    recomputed here: per configuration the mean unseen success over the seeds evaluated so
    far, each seed's figure, and "not run yet" where none is."""
    import json

    import numpy as np

    folder = ROOT / "results" / "sweeps" / "study"
    study = json.loads((folder / "study.json").read_text())
    printed = _results_table("--study", "study")
    assert printed == (folder / "table.md").read_text(), \
        "results/sweeps/study/table.md is stale: python scripts/results_table.py --study study > it"
    assert folder / "table.md" in _includes(RESULTS_PAGE)
    out = printed.splitlines()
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
    """`scripts/results_table.py --sweep NAME` (the per-seed tables of docs/results.md, kept as
    results/sweeps/NAME/table.md and included there) against the kept JSON files: every seed
    of every configuration has a row, and its unseen cell is that seed's final model's success
    and 95% interval as `arm6r eval` wrote them; where the checkpoint after 10,000 decisions
    or the best model was evaluated, its success; and the decisions and minutes the run's own
    summary.json says it trained."""
    import json

    from arm6r_gym.envs.registry import spec_of

    for name in ("viapoint_reliable", "viapoint_demos300", "tasks_viapoint_dense", "tasks_study"):
        folder = ROOT / "results" / "sweeps" / name
        study = json.loads((folder / "study.json").read_text())
        printed = _results_table("--sweep", name)
        assert printed == (folder / "table.md").read_text(), \
            f"results/sweeps/{name}/table.md is stale: python scripts/results_table.py --sweep {name} > it"
        assert folder / "table.md" in _includes(RESULTS_PAGE), name
        head, _, *out = printed.splitlines()
        column = {title: i for i, title in enumerate(head.strip("| ").split(" | "))}
        seeds = [(c["env_id"], seed) for c in study["configurations"] for seed in c["per_seed"]]
        assert len(out) == len(seeds) == sum(len(c["seeds"]) for c in study["configurations"]), name
        for line, (env_id, seed) in zip(out, seeds):
            cells = [cell.strip() for cell in line.strip()[1:-1].split("|")]
            assert len(cells) == len(column), line
            assert cells[1] == str(seed), line
            spec = spec_of(env_id)
            assert spec.mode in cells[0] and (spec.task == "Grasp" or spec.task in cells[0]), line
            run = f"sac_{env_id}_s{seed}"
            final = folder / "eval_unseen" / f"{run}_model.json"
            if not final.exists():
                assert cells[2] == "not run yet" and not any(cells[3:]), line
                continue
            assert cells[column["unseen: final model (100 ep.)"]] == _success_cell(final), (name, line)
            early = folder / "eval_unseen" / f"{run}_checkpoints_model_10000_steps.json"
            if early.exists():              # the 10,000-decision checkpoint's column
                success = f"{100 * json.loads(early.read_text())['success_rate']:.0f}% ("
                assert cells[column["unseen: at 10,000 decisions (minute)"]].startswith(success), line
            best = folder / "eval_unseen" / f"{run}_best_model.json"
            if best.exists():
                assert cells[column["unseen: best model (100 ep.)"]] == _success_cell(best), line
            summary = json.loads((folder / "runs" / run / "summary.json").read_text())
            assert cells[column["trained: decisions (minutes)"]] == \
                f"{summary['timesteps']:,} ({summary['wall_time_s'] / 60:.1f})", line



def test_the_tasks_studys_seed_3_trained_its_configurations_decisions():
    """The tasks study's seed 3 outside the bar (docs/results.md, "Seed 3 at a decision
    budget"): every kept seed-3 run trained exactly as many decisions as its configuration's
    seeds 1 and 2 did on average (rounded), from their own kept summary.json files, with the
    study's demonstrations; the bar's seed 3 (tasks_viapoint_dense) is the 30-minute run it
    was."""
    import json

    import yaml

    folder = ROOT / "results" / "sweeps" / "tasks_study"
    bar = yaml.safe_load((ROOT / "configs" / "sweeps" / "tasks_viapoint_dense.yml").read_text())["envs"]
    spec = yaml.safe_load((folder / "spec.yml").read_text())

    def summary(env_id, seed):
        path = folder / "runs" / f"sac_{env_id}_s{seed}" / "summary.json"
        return json.loads(path.read_text()) if path.exists() else None

    for env_id in spec["envs"]:
        third = summary(env_id, 3)
        if third is None:
            continue
        first, second = summary(env_id, 1), summary(env_id, 2)
        if env_id in bar:
            assert third["wall_time_s"] >= 0.99 * 60 * spec["max_minutes"], env_id
            continue
        assert third["timesteps"] == round((first["timesteps"] + second["timesteps"]) / 2), env_id
        config = yaml.safe_load((folder / "runs" / f"sac_{env_id}_s3" / "config.yml").read_text())
        assert config["demos"] == spec["hp"]["demos"] and config["env_id"] == env_id, env_id


def _success_cell(path):
    """An `arm6r eval` JSON's success and 95% interval as the tables print them."""
    import json

    r = json.loads(path.read_text())
    lo, hi = r["success_ci95"]
    return f"{100 * r['success_rate']:.0f}% ({100 * lo:.0f}–{100 * hi:.0f})"
