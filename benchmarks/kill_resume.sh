#!/usr/bin/env bash
# Kill `arm6r train` (SIGKILL) at a random moment 6-12 s into a run that checkpoints every 10
# steps, then --resume it; six times. Prints the newest checkpoint files at each kill and
# whether the resume started: checkpoints are written atomically, so every kill leaves one to resume from.
set -uo pipefail
work=$(mktemp -d)
ok=0
for i in 1 2 3 4 5 6; do
  arm6r train --env Arm6RBallGraspViaPoint-v0 --out "$work/run$i" --timesteps 20000 --checkpoint-freq 10 \
    --no-progress --log-every 0 --hp learning_starts=12 eval_freq=1000 eval_episodes=1 buffer_size=20000 \
    batch_size=16 "policy_kwargs={net_arch: [16]}" >/dev/null 2>&1 &
  pid=$!
  sleep "$(python3 -c 'import random; print(round(random.uniform(6, 12), 2))')"
  kill -9 "$pid"; wait "$pid" 2>/dev/null
  printf 'kill %s: %s\n' "$i" "$(ls "$work/run$i/checkpoints" | tail -2 | tr '\n' ' ')"
  if arm6r train --env Arm6RBallGraspViaPoint-v0 --out "$work/run$i" --timesteps 20000 --max-minutes 0.05 \
      --resume --no-progress --log-every 0 >"$work/out$i" 2>&1; then
    ok=$((ok + 1)); grep -o 'resuming.*' "$work/out$i" | head -1
  else
    tail -1 "$work/out$i"
  fi
done
echo "resumed $ok of 6"
rm -rf "$work"
