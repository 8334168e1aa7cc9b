#!/usr/bin/env bash
# The README's "Learning that holds on every seed": SAC on ViaPoint, dense and sparse + HER,
# seeds 1-5, 20 minutes per run on one core, two at a time (about 100 minutes on 2 cores);
# then the small files, every final model on 100 unseen episodes, the table, the figure,
# and the published models: per reward, the final model with the best unseen success (the
# lowest seed on a tie). Resumable: run it again after an interruption.
set -euo pipefail
out=runs/sweeps/viapoint_reliable
if [ -d "$out" ]; then resume=--resume; else resume=; fi
arm6r sweep configs/sweeps/viapoint_reliable.yml --out "$out" $resume
scripts/keep_sweep_files.sh "$out"
MODELS=model scripts/eval_sweep_models.sh "$out" 100 > results/sweeps/viapoint_reliable/eval_unseen.md
python scripts/results_table.py --sweep viapoint_reliable > results/sweeps/viapoint_reliable/table.md
arm6r plot curves --study results/sweeps/viapoint_reliable --out docs/viapoint_reliable.png --force
python - <<'PY'
import json, shutil
from pathlib import Path
unseen = Path("results/sweeps/viapoint_reliable/eval_unseen")
for env_id, name in (("Arm6RBallGraspViaPointDense-v0", "sac_viapoint_dense"), ("Arm6RBallGraspViaPoint-v0", "sac_her_viapoint")):
    scores = {int(f.stem.split("_s")[-1].split("_")[0]): json.loads(f.read_text())["success_rate"]
              for f in unseen.glob(f"sac_{env_id}_s*_model.json") if not f.stem.endswith("_best_model")}
    seed = max(sorted(scores), key=lambda s: scores[s])
    shutil.copy(f"runs/sweeps/viapoint_reliable/runs/sac_{env_id}_s{seed}/model.zip", f"models/{name}.zip")
    print(f"models/{name}.zip <- seed {seed} ({100 * scores[seed]:.0f}% on 100 unseen episodes)")
PY
