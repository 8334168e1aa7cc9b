#!/usr/bin/env bash
# Regenerates every figure and number docs/results.md quotes (except the trained baselines,
# see scripts/train_baselines.sh). Writes results/*.json and docs/*.{png,gif}.
# Run from the repository root in an environment where `pip install -e .` was done.
set -euo pipefail
mkdir -p results docs

# Reference (planner-only) policy, 500 episodes on seeds 100000.. (never used while writing it)
for mode in ViaPoint ViaSequence; do
  for interp in cubic quintic spline; do
    arm6r eval --env "Arm6RBallGrasp${mode}-v0" --policy planner --interpolation "$interp" \
      --episodes 500 --seed 100000 --no-progress --json "results/planner_${mode}_${interp}.json" --force
  done
done
for mode in EEDelta JointDelta; do
  arm6r eval --env "Arm6RBallGrasp${mode}-v0" --policy planner --episodes 500 --seed 100000 \
    --no-progress --json "results/planner_${mode}.json" --force
done

# The published models (the best final models of configs/sweeps/viapoint_demos300.yml)
arm6r eval --env Arm6RBallGraspViaPointDense-v0 --policy models/sac_viapoint_dense.zip --episodes 500 \
  --seed 100000 --no-progress --json results/published_sac_viapoint_dense.json --force
arm6r eval --env Arm6RBallGraspViaPoint-v0 --policy models/sac_her_viapoint.zip --episodes 500 \
  --seed 100000 --no-progress --json results/published_sac_her_viapoint.json --force

# Robustness under domain randomization: the planner and the published models, each factor
# alone at its mild and strong range and all together (500 unseen episodes a cell; resumable),
# and the planner under the mild preset on every task and action mode
python -m arm6r_gym.apps.robustness --out results/robustness --episodes 500 --jobs "$(nproc)" \
  --figure docs/robustness.png > /dev/null
python -m arm6r_gym.apps.robustness --out results/robustness --planner-everywhere mild --episodes 100 \
  --jobs "$(nproc)" > /dev/null

# The source's cubic-vs-quintic comparison, measured in the physics
arm6r compare-planners --n 100 --seed 0 --no-progress --json results/compare_planners.json --force \
  | tee results/compare_planners.md

# Figures
arm6r plot trajectory --joint 3 --seed 0 --out docs/joint3_cubic_vs_quintic.png --force
arm6r plot trajectory --joint 3 --seed 0 --spline --out docs/joint3_cubic_quintic_spline.png --force
arm6r demo --interpolation quintic --seed 3 --out docs/ball_grasp_quintic.gif --force
if command -v xvfb-run >/dev/null; then
  xvfb-run -a -s "-screen 0 1280x800x24" arm6r gui --exit-after 6 --screenshot docs/gui.png
  xvfb-run -a -s "-screen 0 1280x800x24" arm6r gui --task OverWall --exit-after 8 --screenshot docs/gui_over_wall.png
fi

# Benchmarks
arm6r bench --only all | tee results/bench.md
# every task beside the ball grasp in the same mode (steps/s, wall time per simulated second)
arm6r bench --only tasks | tee results/bench_tasks.md
# the pipeline's levers: the ramp, cheaper physics against the grasp, coarser setpoints, the overhead floor
python benchmarks/pipeline_levers.py | tee results/pipeline_levers.md
# beside panda-gym and Gymnasium-Robotics (builds their venv once; needs the package index)
if [ "${COMPARE:-1}" = 1 ]; then benchmarks/bench_compare.sh | tee results/bench_compare.md; fi
