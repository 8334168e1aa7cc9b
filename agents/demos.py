"""Planner demonstrations for off-policy training: whole episodes of the planner-only reference
policy (:class:`~arm6r_gym.agents.planner.PlannerPolicy`) stored in a model's replay buffer
before it learns (the ``demos`` hyperparameter), so that a sparse reward has successes in the
buffer from the first update."""

from __future__ import annotations

import copy

import numpy as np

__all__ = ["add_demonstrations"]


def add_demonstrations(model, env, episodes: int) -> int:
    """Run the planner policy for ``episodes`` whole episodes in the training VecEnv and store
    its transitions in the model's replay buffer (HER relabels them like any others) through
    the buffer's public ``add``, as SB3 stores the agent's own (the next observation of a
    finished episode is its terminal one); they do not count as the agent's timesteps and
    ``learn`` resets the env after them. Returns the number of transitions added."""
    from arm6r_gym.agents.planner import PlannerPolicy

    planner = PlannerPolicy(env)
    obs = env.reset()
    done_episodes, added = 0, 0
    while done_episodes < episodes:
        actions, _ = planner.predict(obs)
        new_obs, rewards, dones, infos = env.step(actions)
        # a VecEnv resets a finished env at once: the episode's true last observation is in its info
        next_obs = copy.deepcopy(new_obs)
        for i, done in enumerate(dones):
            last = infos[i].get("terminal_observation") if done else None
            if last is not None:
                if isinstance(next_obs, dict):
                    for key in next_obs:
                        next_obs[key][i] = last[key]
                else:
                    next_obs[i] = last
        model.replay_buffer.add(obs, next_obs, model.policy.scale_action(actions), rewards, dones, infos)
        obs = new_obs
        added += len(actions)
        done_episodes += int(np.sum(dones))
    # learn() resets the env: a demo episode another env of the vector had not finished is
    # closed in the HER buffer as a truncation (a plain buffer stores each next_obs, so a
    # partial episode there needs nothing)
    if hasattr(model.replay_buffer, "truncate_last_trajectory"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model.replay_buffer.truncate_last_trajectory()
    return added
