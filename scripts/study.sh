#!/usr/bin/env bash
# The action-space study (docs/results.md#the-action-space-study), resumable across sittings:
#   scripts/study.sh            train what is not done yet (20 min per run, 2 at a time),
#                               keep the small files, evaluate every final model on 100
#                               unseen episodes, regenerate the table and the figure
#   scripts/study.sh --report   only the last two, from the kept files (no training)
# The ViaPoint runs are the sweep configs/sweeps/viapoint_reliable.yml's (same command and
# seeds): their folders (or, where those are gone, their kept small files, whose summaries
# mark them done) are copied in before the study resumes, so they are not run twice, and
# their unseen evaluations are copied with them.
set -euo pipefail
if [ "${1:-}" != "--report" ]; then
  mkdir -p runs/sweeps/study/runs results/sweeps/study/eval_unseen
  for src in runs/sweeps/viapoint_reliable/runs results/sweeps/viapoint_reliable/runs; do
    for run in "$src"/*/; do
      [ -d "$run" ] && [ ! -e "runs/sweeps/study/runs/$(basename "$run")" ] && cp -r "$run" runs/sweeps/study/runs/
    done
  done
  cp -n results/sweeps/viapoint_reliable/eval_unseen/*_model.json results/sweeps/study/eval_unseen/
  arm6r sweep configs/sweeps/study.yml --out runs/sweeps/study --resume
  scripts/keep_sweep_files.sh runs/sweeps/study
  # final models not yet evaluated (the copied ViaPoint folders have no model.zip)
  MODELS=model scripts/eval_sweep_models.sh runs/sweeps/study 100 > results/sweeps/study/eval_unseen.md
fi
arm6r sweep configs/sweeps/study.yml --out results/sweeps/study --report > /dev/null   # trains nothing
arm6r plot curves --study results/sweeps/study --out docs/study_curves.png --force
python scripts/results_table.py --study study | tee results/sweeps/study/table.md
