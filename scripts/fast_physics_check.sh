#!/usr/bin/env bash
# The fastest physics that still holds the ball (docs/results.md#cheaper-physics): 120 Hz with 100
# solver iterations. The reference policy in every mode and interpolation, and the published
# models, on 100 unseen episodes each (seeds 100000..), two evaluations at a time; JSON in
# results/fast_physics/, a table on stdout.
#   scripts/fast_physics_check.sh [EPISODES]
set -euo pipefail
episodes=${1:-100}
out=results/fast_physics
mkdir -p "$out"
kw='{physics_hz: 120, solver_iterations: 100}'
{
  for mode in ViaPoint ViaSequence; do
    for interp in cubic quintic spline; do echo "Arm6RBallGrasp${mode}-v0 planner $interp planner_${mode}_${interp}"; done
  done
  echo "Arm6RBallGraspEEDelta-v0 planner quintic planner_EEDelta"
  echo "Arm6RBallGraspJointDelta-v0 planner quintic planner_JointDelta"
  echo "Arm6RBallGraspViaPointDense-v0 models/sac_viapoint_dense.zip quintic published_sac_viapoint_dense"
  echo "Arm6RBallGraspViaPoint-v0 models/sac_her_viapoint.zip quintic published_sac_her_viapoint"
} | xargs -P 2 -L 1 bash -c 'OMP_NUM_THREADS=1 arm6r eval --env "$0" --policy "$1" --interpolation "$2" \
    --episodes '"$episodes"' --seed 100000 --env-kwargs "'"$kw"'" --no-progress --json "'"$out"'/$3.json" --force \
    > /dev/null && echo "evaluated $3" >&2'
python - "$out" <<'PY'
import json, sys
from pathlib import Path
print("| policy | env | interpolation | success at 120 Hz / 100 iterations (95% CI) | at the default (results/) |")
print("|---|---|---|---:|---:|")
for f in sorted(Path(sys.argv[1]).glob("*.json")):
    r = json.loads(f.read_text())
    ref = Path("results") / f.name
    base = json.loads(ref.read_text()) if ref.exists() else None
    lo, hi = r["success_ci95"]
    interp = f.stem.rsplit("_", 1)[-1] if f.stem.startswith("planner_Via") else "quintic"
    print(f"| {r['policy']} | {r['env_id']} | {interp} | {100 * r['success_rate']:.1f}% ({100 * lo:.1f}-{100 * hi:.1f}) | "
          + (f"{100 * base['success_rate']:.1f}% ({base['episodes']} ep.)" if base else "—") + " |")
PY
