#!/usr/bin/env bash
# docs/results.md#the-learners-speed: the learner's decisions per second by backend and setting
# (arm6r bench --only train, results/bench_train.md) and SBX's SAC with 128x128 networks
# trained on ViaPoint dense, ViaPoint sparse + HER and EEDelta dense, 3 seeds each, beside
# SB3's SAC with the published settings (results/sweeps/viapoint_demos300 and
# results/sweeps/study), in results/learner.md. Resumable: a finished run is never rerun.
#   scripts/learner_study.sh            trains, keeps the small files, writes the tables
#   REPORT=1 scripts/learner_study.sh   the comparison table from the kept files only
set -euo pipefail
if [ "${REPORT:-0}" != 1 ]; then
  arm6r bench --only train | tee results/bench_train.md
  for name in learner_sbx_viapoint learner_sbx_eedelta; do
    out=runs/sweeps/$name
    resume=""
    [ -d "$out" ] && resume=--resume
    arm6r sweep "configs/sweeps/$name.yml" --out "$out" --max-concurrent 2 $resume
    scripts/keep_sweep_files.sh "$out"
  done
fi
python scripts/results_table.py --learner > results/learner.md
# EEDelta dense, each seed of both backends, against decisions and against wall time
runs=()
for s in 1 2 3; do
  runs+=("results/sweeps/study/runs/sac_Arm6RBallGraspEEDeltaDense-v0_s$s"
         "results/sweeps/learner_sbx_eedelta/runs/sbx_sac_Arm6RBallGraspEEDeltaDense-v0_s$s")
done
arm6r plot curves --runs "${runs[@]}" --out docs/learner_eedelta.png --force
