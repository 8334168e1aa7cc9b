"""Diagnosis figures for a trained model: the stochastic policy's action
spread at an episode's first observation, and a step-by-step trace of a few episodes
(asked via-point, gripper, clipped distance, held, ball lift, reward).

    python scripts/policy_spread.py RUN/model.zip Arm6RBallGraspViaPointDense-v0 [--stay]
"""

import sys

import gymnasium as gym
import numpy as np
from stable_baselines3 import SAC

import arm6r_gym  # noqa: F401


def main(path: str, env_id: str, stay: bool) -> None:
    env = gym.make(env_id, action_mode_kwargs={"unreachable": "stay"} if stay else None)
    model = SAC.load(path)
    obs, _ = env.reset(seed=3)
    acts = np.stack([model.predict(obs, deterministic=False)[0] for _ in range(500)])
    print("action std per entry:", np.round(acts.std(0), 3))
    for ep in range(3):
        obs, _ = env.reset(seed=1000 + ep)
        print(f"episode {ep}: ball {np.round(obs['achieved_goal'], 3)}")
        for t in range(10):
            a, _ = model.predict(obs, deterministic=True)
            T, close, _ = env.unwrapped.action_mode.decode(a, env.unwrapped.robot.hand_pose())
            obs, r, term, trunc, info = env.step(a)
            print(f"  {t}: ask {np.round(T[:3, 3], 3)} close={close} clipped={info['clipped']:.3f} "
                  f"held={info['ball_held']} lift={info['ball_lift']:.3f} reward={r:.3f}")
            if term or trunc:
                break


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], "--stay" in sys.argv[3:])
