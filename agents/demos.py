"""Demonstrations for off-policy training, stored in a model's replay buffer before it learns,
so that a sparse reward has successes in the buffer from the first update: the episodes of a
Minari dataset (``demos_dataset: PATH_OR_ID``, :func:`add_dataset_demonstrations`; recorded
by ``arm6r dataset``, :mod:`~arm6r_gym.agents.dataset`), or ``N`` whole episodes of the
planner-only reference policy (``demos: N``, :func:`add_demonstrations`), which the same
recorder records into a temporary dataset first: one recorder for the datasets and the demos."""

from __future__ import annotations

import signal

import numpy as np

__all__ = ["DEMO_REF_EPISODES", "add_dataset_demonstrations", "add_demonstrations", "check_dataset_env",
           "check_dataset_source"]

#: The reference scores a dataset stores (random actions, the planner) are of no use to the
#: demos' temporary one: it measures them on one episode each, the fewest the recorder takes.
DEMO_REF_EPISODES = 1


def add_demonstrations(model, env, episodes: int, env_id: str, env_kwargs: dict | None = None, seed: int = 0,
                       progress: bool = False) -> dict:
    """Record ``episodes`` whole episodes of the planner on ``env_id`` (made with the training
    env's ``env_kwargs``; episode k resets with ``seed + k``) with ``arm6r dataset``'s recorder
    (:func:`~arm6r_gym.agents.dataset.record_dataset`) into a temporary Minari dataset, and
    store them in the model's replay buffer as :func:`add_dataset_demonstrations` does (HER
    relabels them like any others); they do not count as the agent's timesteps. The dataset
    is removed afterwards. Needs Minari (the ``minari`` extra, which ``train`` includes on
    Python 3.11 and later). Returns :func:`add_dataset_demonstrations`' counts."""
    import tempfile

    from arm6r_gym.agents.dataset import import_minari, record_dataset
    from arm6r_gym.agents.evaluate import Interrupted

    try:
        import_minari(recording=True)
    except ImportError as err:
        raise ImportError(f"demos: {episodes} records the planner's episodes with Minari's recorder: {err}") from None
    with tempfile.TemporaryDirectory(prefix="arm6r-demos-") as root:
        try:
            summary = record_dataset(env_id, "planner", episodes, out=root, seed=seed, name="demos",
                                     ref_episodes=DEMO_REF_EPISODES, progress=progress, env_kwargs=env_kwargs,
                                     command=f"arm6r train (demos: {episodes})")
        except Interrupted as stopped:           # said as the training it is, not as a dataset
            raise Interrupted(stopped.signum, f"interrupted by {signal.Signals(stopped.signum).name} while "
                                              f"recording the planner's demonstrations (demos: {episodes}), before "
                                              "training started; nothing to save; run the same command again"
                              ) from None
        return add_dataset_demonstrations(model, env, summary["path"], env_id, env_kwargs)


#: ``gym.make`` keywords that change neither the dynamics, nor the observations, nor the rewards.
_PRESENTATION_KWARGS = ("render_mode", "render_width", "render_height", "timing_info")


def check_dataset_env(dataset, env_id: str, env_kwargs: dict | None = None, env=None) -> None:
    """ValueError unless ``dataset`` was recorded on ``env_id`` with the same env keywords
    (those of presentation aside, a missing one taken at the env's default) and, where
    ``env`` (an env or VecEnv) is given, the same spaces as it."""
    import importlib
    import inspect

    import gymnasium as gym

    from arm6r_gym.agents.evaluate import spaces_compatible

    name = dataset.spec.dataset_id
    spec = dataset.spec.env_spec
    if spec is None:
        raise ValueError(f"dataset {name} records no env spec: cannot check it was recorded on {env_id}")
    if spec.id != env_id:
        raise ValueError(f"dataset {name} was recorded on {spec.id}, not on the training env {env_id}: its "
                         "transitions (rewards, dynamics) are another env's")
    module, _, attr = gym.spec(env_id).entry_point.partition(":")
    cls = getattr(importlib.import_module(module), attr)
    defaults = {k: p.default for k, p in inspect.signature(cls.__init__).parameters.items()
                if p.default is not inspect.Parameter.empty}
    registered = dict(gym.spec(env_id).kwargs)
    recorded = {**defaults, **registered, **dict(spec.kwargs)}
    training = {**defaults, **registered, **dict(env_kwargs or {})}
    differ = sorted(k for k in set(recorded) | set(training)
                    if k not in _PRESENTATION_KWARGS and recorded.get(k) != training.get(k))
    if differ:
        shown = ", ".join(f"{k}: {recorded.get(k)!r} in the dataset, {training.get(k)!r} here" for k in differ[:3])
        raise ValueError(f"dataset {name} was recorded with other env keywords than training uses ({shown})")
    for space in ("observation_space", "action_space"):
        if env is not None and not spaces_compatible(getattr(dataset, space), getattr(env, space)):
            raise ValueError(f"dataset {name}: its {space} {getattr(dataset, space)} does not match the training "
                             f"env's {getattr(env, space)}")


def check_dataset_source(source: str | None, env_id: str, env_kwargs: dict | None = None) -> None:
    """``demos_dataset``'s check before a run starts: ValueError unless the Minari dataset
    ``source`` (a folder or an id) was recorded on ``env_id`` with ``env_kwargs``
    (:func:`check_dataset_env`; the spaces are checked against the training env later). None
    passes."""
    if source is None:
        return
    from arm6r_gym.agents.dataset import open_dataset

    check_dataset_env(open_dataset(source), env_id, env_kwargs)


def add_dataset_demonstrations(model, env, source: str, env_id: str, env_kwargs: dict | None = None) -> dict:
    """Store every transition of the Minari dataset ``source`` (a folder or an id, see
    :func:`~arm6r_gym.agents.dataset.open_dataset`) in the model's replay buffer, through its
    public ``add``, as SB3 stores the agent's own: observation, next observation, action
    (scaled as SB3 scales the agent's), reward, done (terminated or truncated, a truncation
    marked ``TimeLimit.truncated`` as SB3 marks a time limit) and the step's recorded info.
    The dataset must be ``env_id``'s with the training env's keywords
    (:func:`check_dataset_env`). With ``n_envs`` > 1 the buffer takes one transition per env
    at a time: episodes are dealt to the env slots (the slot with the fewest transitions takes
    the next) and added side by side until a slot runs out; what the other slots have left is
    not added (counted in ``left_out``). Returns ``{"transitions", "episodes", "left_out"}``."""
    import warnings

    from arm6r_gym.agents.dataset import open_dataset

    dataset = open_dataset(source)
    check_dataset_env(dataset, env_id, env_kwargs, env)
    n_envs = int(env.num_envs)
    slots: list[list] = [[] for _ in range(n_envs)]
    lengths = [0] * n_envs
    episodes = 0
    for episode in dataset.iterate_episodes():
        i = int(np.argmin(lengths))
        slots[i].append(episode)
        lengths[i] += len(episode.rewards)
        episodes += 1
    streams = [_transitions(eps) for eps in slots]
    rounds = min(lengths) if lengths else 0
    for _ in range(rounds):
        rows = [next(s) for s in streams]
        obs = _as_model_sees(model, _stack([r[0] for r in rows]))
        next_obs = _as_model_sees(model, _stack([r[1] for r in rows]))
        actions = np.stack([r[2] for r in rows])
        rewards = np.array([r[3] for r in rows], dtype=np.float32)
        dones = np.array([r[4] for r in rows])
        infos = [r[5] for r in rows]
        model.replay_buffer.add(obs, next_obs, model.policy.scale_action(actions), rewards, dones, infos)
    left_out = sum(lengths) - rounds * n_envs
    if left_out and hasattr(model.replay_buffer, "truncate_last_trajectory"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model.replay_buffer.truncate_last_trajectory()
    return {"transitions": rounds * n_envs, "episodes": episodes, "left_out": left_out}


def _transitions(episodes):
    """(obs, next_obs, action, reward, done, info) of each step of ``episodes``, in order."""
    for ep in episodes:
        obs, n = ep.observations, len(ep.rewards)
        infos = ep.infos or {}
        for t in range(n):
            term, trunc = bool(ep.terminations[t]), bool(ep.truncations[t])
            info = {k: v[t + 1].item() for k, v in infos.items() if hasattr(v, "__len__") and len(v) == n + 1}
            info["TimeLimit.truncated"] = trunc and not term
            yield (_at(obs, t), _at(obs, t + 1), np.asarray(ep.actions[t]), float(ep.rewards[t]),
                   term or trunc, info)


def _at(obs, t):
    return {k: np.asarray(v[t]) for k, v in obs.items()} if isinstance(obs, dict) else np.asarray(obs[t])


def _as_model_sees(model, batch):
    """A batch of env observations in the layout of the model's own: SB3 moves an image's
    channels first (its ``VecTransposeImage``) where the env, and so the dataset, has them last."""
    if not isinstance(batch, dict):
        return batch
    out = {}
    for key, value in batch.items():
        want = tuple(model.observation_space[key].shape)
        if value.ndim == 4 and value.shape[1:] != want and value.shape[1:] == (*want[1:], want[0]):
            value = np.ascontiguousarray(np.moveaxis(value, -1, 1))
        out[key] = value
    return out


def _stack(rows):
    if isinstance(rows[0], dict):
        return {k: np.stack([r[k] for r in rows]) for k in rows[0]}
    return np.stack(rows)
