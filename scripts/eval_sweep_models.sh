#!/usr/bin/env bash
# Evaluate every run of a sweep on episodes no run has seen (seeds 100000+): its final model
# and its best model (best_model.zip, picked on the run's own evaluation seeds, 10000+seed),
# EPISODES each (skipping those evaluated since the model last changed), written as JSON
# beside the sweep's kept files, then one table on stdout:
#   scripts/eval_sweep_models.sh runs/sweeps/viapoint_reliable [EPISODES]
set -euo pipefail
src=${1:?sweep folder}
episodes=${2:-100}
dst=results/sweeps/$(basename "$src")/eval_unseen
mkdir -p "$dst"
# one evaluation per core at a time (JOBS, default: the number of cores); MODELS=model skips
# the best models; MODELS=checkpoints/model_10000_steps evaluates that checkpoint of every run
# (its JSON: RUN_checkpoints_model_10000_steps.json)
for run in "$src"/runs/*/; do
  for model in ${MODELS:-model best_model}; do
    # skip a model whose evaluation is newer than it (a resumed study evaluates only what is new)
    # (an if, not &&: a skipped last model must not fail the loop, and so the pipeline)
    if [ -f "$run/$model.zip" ] && [ ! "$dst/$(basename "$run")_${model//\//_}.json" -nt "$run/$model.zip" ]; then
      echo "$run $model"
    fi
  done
done | xargs -r -P "${JOBS:-$(nproc)}" -L 1 bash -c '
  run=$0; model=$1; name=$(basename "$run")
  env_id=$(sed -n "s/^env_id: //p" "$run/config.yml")
  # the env options the run trained with (e.g. a pinned solver_iterations), as one YAML mapping
  env_kwargs=$(python -c "import sys, json, yaml; print(json.dumps(yaml.safe_load(open(sys.argv[1])).get(\"env_kwargs\") or {}))" "$run/config.yml")
  OMP_NUM_THREADS=1 arm6r eval --env "$env_id" --policy "$run/$model.zip" --episodes '"$episodes"' \
    --env-kwargs "$env_kwargs" --seed 100000 --no-progress --json "'"$dst"'/${name}_${model//\//_}.json" --force > /dev/null
  echo "evaluated $name/$model" >&2'

python - "$dst" <<'PY'
import json, sys
from pathlib import Path
rows = ["| run | model | success (95% CI) | decisions / episode | IK failures / episode | reached / held / lifted |",
        "|---|---|---:|---:|---:|---|"]
for f in sorted(Path(sys.argv[1]).glob("*.json")):
    r = json.loads(f.read_text())
    if "_checkpoints_model_" in f.stem:            # RUN_checkpoints_model_N_steps
        run, n = f.stem.split("_checkpoints_model_")
        model = f"at {int(n.removesuffix('_steps')):,} decisions"
    else:
        run, model = f.stem.rsplit("_model", 1)[0].removesuffix("_best"), "best" if f.stem.endswith("best_model") else "final"
    lo, hi = r["success_ci95"]
    st = r.get("stages", {})
    rows.append(f"| {run} | {model} | {100 * r['success_rate']:.0f}% ({100 * lo:.0f}–{100 * hi:.0f}) | "
                f"{r['mean_decisions']:.2f} | {r['ik_failures_per_episode']:.2f} | "
                + " / ".join(f"{100 * st.get(k, 0):.0f}%" for k in ("reached", "held", "lifted")) + " |")
print("\n".join(rows))
PY
