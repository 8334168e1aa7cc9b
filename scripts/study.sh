#!/usr/bin/env bash
# The action-space study of the README, resumable across sittings (issue 12):
#   scripts/study.sh            train what is not done yet (20 min per run, 2 at a time),
#                               keep the small files, evaluate every run on 100 unseen
#                               episodes, regenerate the table and the figure
#   scripts/study.sh --report   only the last three, from the kept files (no training)
# The ViaPoint runs are the sweep configs/sweeps/viapoint_reliable.yml's (same command and
# seeds); their folders are copied in before the study resumes, so they are not run twice.
set -euo pipefail
if [ "${1:-}" != "--report" ]; then
  mkdir -p runs/sweeps/study/runs
  for run in runs/sweeps/viapoint_reliable/runs/*/; do
    [ -d "$run" ] && [ ! -e "runs/sweeps/study/runs/$(basename "$run")" ] && cp -r "$run" runs/sweeps/study/runs/
  done
  arm6r sweep configs/sweeps/study.yml --out runs/sweeps/study --resume
  scripts/keep_sweep_files.sh runs/sweeps/study
  scripts/eval_sweep_models.sh runs/sweeps/study 100 > results/sweeps/study/eval_unseen.md
fi
arm6r sweep configs/sweeps/study.yml --out results/sweeps/study --report > /dev/null   # trains nothing
arm6r plot curves --study results/sweeps/study --out docs/study_curves.png --force
cat results/sweeps/study/study.md
