#!/usr/bin/env bash
# docs/results.md#learning-the-new-tasks: SAC on the new tasks (Place, OverWall, Intercept),
# 30 minutes per run on one core, two at a time; then the small files, every final and best
# model on 100 unseen episodes, the per-seed table and the banded curves. Resumable: run it
# again after an interruption (a finished run is never rerun).
#   scripts/tasks_study.sh [NAME]   NAME: configs/sweeps/NAME.yml, default tasks_viapoint_dense
#       (the bar: ViaPoint dense, 3 seeds per task); tasks_study = every configuration (copy
#       tasks_viapoint_dense's run folders into its runs/ first: --resume skips them)
#   REPORT=1 scripts/tasks_study.sh [NAME]   the table and the figure from the kept files only
set -euo pipefail
name=${1:-tasks_viapoint_dense}
out=runs/sweeps/$name
if [ "${REPORT:-0}" != 1 ]; then
  resume=""
  [ -d "$out" ] && resume=--resume
  arm6r sweep "configs/sweeps/$name.yml" --out "$out" --max-concurrent 2 $resume
  scripts/keep_sweep_files.sh "$out"
  scripts/eval_sweep_models.sh "$out" 100 > "results/sweeps/$name/eval_unseen.md"
fi
python scripts/results_table.py --sweep "$name" > "results/sweeps/$name/table.md"
arm6r plot curves --study "results/sweeps/$name" --out "docs/$name.png" --force
