#!/usr/bin/env bash
# The ball-intercept planners (docs/environments/ball-intercept.md#the-reference-planner) on 500
# unseen episodes each (seeds 100000.., never used while writing them): the reference planner in
# ViaPoint and ViaSequence with every interpolation and in EEDelta and JointDelta, and the
# motion-ignoring planner in every mode; JSON in results/intercept/, the table in
# results/intercept/planner.md. Then the docs' GIF of one episode.
#   scripts/intercept_check.sh [EPISODES]
set -euo pipefail
episodes=${1:-500}
OMP_NUM_THREADS=1 python scripts/intercept_check.py --episodes "$episodes" --seed 100000 --out results/intercept
arm6r eval --env Arm6RBallInterceptViaPoint-v0 --policy planner --episodes 1 --seed 3 --no-progress \
  --video docs/ball_intercept.gif --force > /dev/null
