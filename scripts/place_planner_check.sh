#!/usr/bin/env bash
# The ball-place reference planner (docs/environments/ball-place.md#the-reference-planner) on
# 500 unseen episodes each (seeds 100000.., never used while writing it): ViaPoint and
# ViaSequence in every interpolation, EEDelta and JointDelta; JSON in results/place/, the
# table in results/place/planner.md (and on stdout). Then the docs' GIF of one episode.
#   scripts/place_planner_check.sh [EPISODES]
set -euo pipefail
episodes=${1:-500}
out=results/place
mkdir -p "$out"
for mode in ViaPoint ViaSequence; do
  for interp in cubic quintic spline; do
    OMP_NUM_THREADS=1 arm6r eval --env "Arm6RBallPlace${mode}-v0" --policy planner --interpolation "$interp" \
      --episodes "$episodes" --seed 100000 --no-progress --json "$out/planner_${mode}_${interp}.json" --force \
      > /dev/null
    echo "evaluated $mode $interp" >&2
  done
done
for mode in EEDelta JointDelta; do
  OMP_NUM_THREADS=1 arm6r eval --env "Arm6RBallPlace${mode}-v0" --policy planner --episodes "$episodes" \
    --seed 100000 --no-progress --json "$out/planner_${mode}.json" --force > /dev/null
  echo "evaluated $mode" >&2
done
python - "$out" <<'PY' | tee "$out/planner.md"
import json, sys
from pathlib import Path
folder = Path(sys.argv[1])
print("| action mode | interpolation | episodes | success (95% CI) | decisions per episode | "
      "IK failures per episode | simulated s per episode |")
print("|---|---|---:|---:|---:|---:|---:|")
names = [f"planner_{m}_{i}" for m in ("ViaPoint", "ViaSequence") for i in ("cubic", "quintic", "spline")]
for name in names + ["planner_EEDelta", "planner_JointDelta"]:
    r = json.loads((folder / f"{name}.json").read_text())
    lo, hi = r["success_ci95"]
    mode = name.split("_")[1]
    interp = name.split("_")[2] if name.count("_") == 2 else "— (closed loop)"
    print(f"| {mode} | {interp} | {r['episodes']} | {100 * r['success_rate']:.1f}% ({100 * lo:.1f}-{100 * hi:.1f}) | "
          f"{r['mean_decisions']:.2f} | {r['ik_failures_per_episode']:.3f} | {r['sim_time_s'] / r['episodes']:.2f} |")
PY
arm6r eval --env Arm6RBallPlaceViaPoint-v0 --policy planner --episodes 1 --seed 3 --no-progress \
  --video docs/ball_place.gif --force > /dev/null
echo "wrote docs/ball_place.gif" >&2
