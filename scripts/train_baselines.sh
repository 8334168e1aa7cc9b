#!/usr/bin/env bash
# The first wave's trained baselines (docs/results.md#history-the-first-wave; one seed each, on
# the 50 ms physics); the published models come from scripts/train_viapoint_reliable.sh. The
# same 45-minute wall-clock budget per run, one core each (torch threads = 1, one env), then
# 500 evaluation episodes on unseen seeds of the best model, and the learning-curve figure.
# Runs the three trainings one after another unless PARALLEL=1 (EEDelta and JointDelta side
# by side after ViaPoint alone).
set -euo pipefail
MINUTES=${MINUTES:-45}
mkdir -p runs results docs

train() {  # env algo out [extra args]
  arm6r train --env "$1" --algo "$2" --out "runs/$3" --timesteps 1000000 --max-minutes "$MINUTES" \
    --seed 1 --no-progress --force "${@:4}" > "runs/$3.log" 2>&1
}
train Arm6RBallGraspViaPointDense-v0 sac sac_viapoint_dense
if [ "${PARALLEL:-0}" = 1 ]; then
  train Arm6RBallGraspEEDelta-v0 sac sac_her_eedelta & train Arm6RBallGraspJointDelta-v0 sac sac_her_jointdelta & wait
else
  train Arm6RBallGraspEEDelta-v0 sac sac_her_eedelta
  train Arm6RBallGraspJointDelta-v0 sac sac_her_jointdelta
fi

for run in sac_viapoint_dense:Arm6RBallGraspViaPointDense-v0 sac_her_eedelta:Arm6RBallGraspEEDelta-v0 \
           sac_her_jointdelta:Arm6RBallGraspJointDelta-v0; do
  name=${run%%:*}; env=${run##*:}
  arm6r eval --env "$env" --policy "runs/$name/best_model.zip" --episodes 500 --seed 100000 \
    --no-progress --json "results/trained_${name}.json"
done
# keep the small files of each run (the curves need nothing else)
for name in sac_viapoint_dense sac_her_eedelta sac_her_jointdelta; do
  mkdir -p "results/runs/$name/eval"
  cp "runs/$name/"{progress.csv,config.yml,command.txt} "results/runs/$name/"
  cp "runs/$name/eval/evaluations.npz" "results/runs/$name/eval/"
  [ -f "runs/$name/summary.json" ] && cp "runs/$name/summary.json" "results/runs/$name/"
done
arm6r plot curves --runs results/runs/sac_viapoint_dense results/runs/sac_viapoint_dense_nograspterm_stopped \
  results/runs/sac_her_eedelta \
  results/runs/sac_her_jointdelta --out docs/learning_curves.png --force
