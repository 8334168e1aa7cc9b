"""RL Baselines3 Zoo hyperparameter files, generated from ``configs/train/<algo>.yml`` (the
one source of truth) into ``configs/zoo/<algo>.yml``.

The zoo passes every key it does not know to the algorithm's constructor, so the trainer's
own keys are translated or dropped: ``her`` becomes ``replay_buffer_class: HerReplayBuffer``
with ``replay_buffer_kwargs``; ``action_noise`` becomes ``noise_type``/``noise_std``;
``vec_env``, ``eval_freq``, ``eval_episodes`` and ``max_minutes`` are zoo command-line flags
(``--vec-env``, ``--eval-freq``, ``--eval-episodes``) or have no zoo twin, and go; so does
``demos`` (planner episodes in the replay buffer before learning): a zoo run learns without
them.

    python -m arm6r_gym.agents.zoo            # rewrite configs/zoo/*.yml
    python -m arm6r_gym.agents.zoo --check    # exit 1 if they are out of date (CI)
"""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

from arm6r_gym.agents.hyperparams import TORCH_ALGOS, load_hyperparams
from arm6r_gym.envs import ENV_IDS

__all__ = ["ZOO_DIR", "render", "to_zoo"]

ZOO_DIR = Path(__file__).resolve().parents[1] / "configs" / "zoo"
_DROPPED = ("vec_env", "eval_freq", "eval_episodes", "max_minutes", "demos", "demos_dataset")
_HEADER = ("# RL Baselines3 Zoo hyperparameters for {algo}, one entry per env id. GENERATED from\n"
           "# configs/train/{algo}.yml by `python -m arm6r_gym.agents.zoo`: edit that file, not this one.\n"
           "#   python -m rl_zoo3.train --algo {algo} --env ENV_ID --gym-packages arm6r_gym \\\n"
           "#       -conf configs/zoo/{algo}.yml\n")


def to_zoo(hp: dict) -> dict:
    """One env's hyperparameters in the zoo's format."""
    out = {k: v for k, v in hp.items() if k not in _DROPPED and k not in ("her", "action_noise")}
    if hp.get("her"):
        out["replay_buffer_class"] = "HerReplayBuffer"
        out["replay_buffer_kwargs"] = dict(hp["her"])
    noise = hp.get("action_noise")
    if noise:
        out["noise_type"] = noise.get("type", "normal")
        out["noise_std"] = float(noise.get("sigma", 0.1))
    return out


def render(algo: str) -> str:
    """The zoo file's text for ``algo`` (every env id, in ENV_IDS order)."""
    # each entry's keys sorted: where merged (<<) keys land among a mapping's own keys differs
    # between PyYAML releases (6.0.4 and 6.0.5), and the file must not depend on that
    data = {env_id: dict(sorted(to_zoo(load_hyperparams(algo, env_id)).items())) for env_id in ENV_IDS}
    return _HEADER.format(algo=algo) + yaml.safe_dump(data, sort_keys=False, default_flow_style=None)


def main(argv: list[str]) -> int:
    stale = []
    for algo in TORCH_ALGOS:
        path = ZOO_DIR / f"{algo}.yml"
        text = render(algo)
        if "--check" in argv:
            if not path.exists() or path.read_text() != text:
                stale.append(str(path))
        else:
            ZOO_DIR.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            print(f"wrote {path}")
    if stale:
        print(f"out of date (run python -m arm6r_gym.agents.zoo): {', '.join(stale)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
