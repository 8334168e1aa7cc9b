#!/usr/bin/env bash
# Copy the small files of a sweep (spec, study, each run's config, logs and evaluations) from
# its folder under runs/ (checkpoints and replay buffers stay there) into results/sweeps/NAME,
# so the tables and curves regenerate without retraining:
#   scripts/keep_sweep_files.sh runs/sweeps/pilot_viapoint_dense
set -euo pipefail
src=${1:?sweep folder}
dst=results/sweeps/$(basename "$src")
mkdir -p "$dst/runs"
for f in spec.yml study.json study.md errors.json; do [ -f "$src/$f" ] && cp "$src/$f" "$dst/"; done
for run in "$src"/runs/*/; do
  name=$(basename "$run")
  mkdir -p "$dst/runs/$name/eval"
  for f in config.yml args.yml resumes.yml command.txt progress.csv summary.json; do
    [ -f "$run/$f" ] && cp "$run/$f" "$dst/runs/$name/"
  done
  [ -f "$run/eval/evaluations.npz" ] && cp "$run/eval/evaluations.npz" "$dst/runs/$name/eval/"
done
echo "kept $(find "$dst" -type f | wc -l) files in $dst"
