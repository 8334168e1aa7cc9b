#!/usr/bin/env bash
# The tasks study's seed 3 at a decision budget (docs/results.md#every-mode-and-reward-on-the-new-tasks).
# Seeds 1 and 2, and the bar's seed 3 of ViaPoint dense, trained 30 minutes each on the
# study's first machine; the study then moved to a machine whose core is about 2x slower on
# this workload (half the decisions in the same minutes), so
# a wall-clock budget would no longer be the same budget. Each remaining seed-3 run trains
# instead for as many decisions as its configuration's seeds 1 and 2 made in their 30
# minutes (their mean, rounded; from the kept summary.json files), with the sweep's
# arguments otherwise (configs/sweeps/tasks_study.yml: 300 planner episodes, checkpoints
# every 10,000 steps; --max-minutes 600 only as a safety cap). Decisions fix what SAC learns
# from (one gradient step per decision), whatever the machine or the load beside it.
# Resumable: a run that reached its decisions is skipped, one with a checkpoint resumes to
# the same total (a run the sweep ended at 30 minutes included), the others start.
#   scripts/tasks_study_seed3.sh [JOBS]      JOBS runs at a time (default 2, one per core)
#   KEPT=results/sweeps/tasks_study OUT=runs/sweeps/tasks_study (the defaults)
set -euo pipefail
kept=${KEPT:-results/sweeps/tasks_study}
out=${OUT:-runs/sweeps/tasks_study}
mkdir -p "$out/logs"
python - "$kept" "$out" <<'PY' | xargs -r -P "${1:-2}" -L 1 bash -c '
  env_id=$0; run=$1; target=$2; log=$(dirname "$run")/../logs/$(basename "$run").log
  if ls "$run"/checkpoints/model_*_steps.zip > /dev/null 2>&1; then
    how=(--resume)
  else
    how=(--hp demos=300)
    [ -d "$run" ] && how+=(--force)     # a folder with no checkpoint: a start that died early
  fi
  echo "arm6r train $env_id seed 3 to $target decisions (${how[0]}) $(date +%T)" >&2
  OMP_NUM_THREADS=1 arm6r train --env "$env_id" --algo sac --seed 3 --out "$run" --timesteps "$target" \
    --max-minutes 600 --no-progress --log-every 0 "${how[@]}" 2> "$log" \
    && echo "done $(basename "$run") $(date +%T)" >&2 || echo "FAILED $(basename "$run") (see $log)" >&2'
import json, sys
from pathlib import Path

import yaml

kept, out = Path(sys.argv[1]), Path(sys.argv[2])
spec = yaml.safe_load((kept / "spec.yml").read_text())
bar = yaml.safe_load(Path("configs/sweeps/tasks_viapoint_dense.yml").read_text())["envs"]
for env_id in spec["envs"]:
    name = f"sac_{env_id}_s3"
    done = [json.loads((kept / "runs" / f"sac_{env_id}_s{s}" / "summary.json").read_text()) for s in (1, 2)]
    target = round(sum(d["timesteps"] for d in done) / 2)
    if env_id in bar:           # the bar's seed 3 ran its 30 minutes on the first machine: as it is
        continue
    summary = out / "runs" / name / "summary.json"
    if summary.exists() and json.loads(summary.read_text())["timesteps"] >= target:
        continue
    print(env_id, out / "runs" / name, target)
PY
