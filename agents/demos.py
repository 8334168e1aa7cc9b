"""Planner demonstrations for off-policy training: whole episodes of the planner-only reference
policy (:class:`~arm6r_gym.agents.planner.PlannerPolicy`) stored in a model's replay buffer
before it learns (the ``demos`` hyperparameter), so that a sparse reward has successes in the
buffer from the first update."""

from __future__ import annotations

import numpy as np

__all__ = ["add_demonstrations"]


def add_demonstrations(model, env, episodes: int) -> int:
    """Run the planner policy for ``episodes`` whole episodes in the training VecEnv and store
    its transitions in the model's replay buffer (HER relabels them like any others), as the
    agent's own would be stored; they do not count as the agent's timesteps. Returns the
    number of transitions added."""
    from arm6r_gym.agents.planner import PlannerPolicy

    planner = PlannerPolicy(env)
    model._last_obs = env.reset()
    done_episodes, added = 0, 0
    while done_episodes < episodes:
        actions, _ = planner.predict(model._last_obs)
        new_obs, rewards, dones, infos = env.step(actions)
        model._store_transition(model.replay_buffer, model.policy.scale_action(actions), new_obs, rewards,
                                dones, infos)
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
