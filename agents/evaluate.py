"""Evaluation of any policy with SB3's ``predict`` signature: planner, random or a saved model.

Episode ``i`` is reset with seed ``seed + i``, so two evaluations with the same seed see the
same balls whatever the policy.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import time
from pathlib import Path

import numpy as np

from arm6r_gym.checks import integer
from arm6r_gym.envs.make import check_env_id, make_env
from arm6r_gym.files import atomic_path, atomic_write_text

__all__ = ["RandomPolicy", "evaluate", "format_report", "load_policy", "wilson_interval"]


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95% Wilson score interval of a success rate.

    >>> [round(v, 3) for v in wilson_interval(98, 100)]
    [0.93, 0.994]
    """
    if n == 0:
        return (0.0, 1.0)
    if successes in (0, n):                            # the closed form, without rounding
        bound = z * z / (n + z * z)
        return (0.0, bound) if successes == 0 else (1.0 - bound, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


class RandomPolicy:
    """Uniform random actions from the action space (seeded)."""

    def __init__(self, env, seed: int = 0):
        self.space = env.action_space
        self.space.seed(seed)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation["observation"])
        if obs.ndim == 1:
            return self.space.sample(), state
        return np.stack([self.space.sample() for _ in range(obs.shape[0])]), state


def load_policy(spec: str, env, seed: int = 0):
    """``"planner"``, ``"random"`` or a path to an SB3 ``.zip``; checks spaces against ``env``."""
    if spec == "planner":
        from arm6r_gym.agents.planner import PlannerPolicy

        return PlannerPolicy(env)
    if spec == "random":
        return RandomPolicy(env, seed)
    path = Path(spec)
    if not path.is_file():
        raise FileNotFoundError(f"model file not found: {path}")
    from stable_baselines3.common.save_util import load_from_zip_file

    try:
        data, _, _ = load_from_zip_file(path, device="cpu", load_data=True)
    except Exception as err:  # noqa: BLE001 - a damaged or foreign zip raises many kinds of error
        raise ValueError(f"{path}: not a Stable-Baselines3 model ({type(err).__name__}: {err})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: not a Stable-Baselines3 model (no 'data' entry in the zip)")
    for name in ("observation_space", "action_space"):
        saved = data.get(name)
        if saved is not None and not spaces_compatible(saved, getattr(env, name)):
            raise ValueError(f"{path}: model {name} {saved} does not match the env's {getattr(env, name)}")
    return _load_any(path)


def spaces_compatible(saved, current) -> bool:
    """Same space type, keys, shapes and dtypes. Box bounds may differ: SB3 feeds Box values
    to the network as they are (it normalises only images), so a model trained before a
    bound was widened still acts correctly."""
    from gymnasium import spaces

    if type(saved) is not type(current):
        return False
    if isinstance(current, spaces.Dict):
        return set(saved.spaces) == set(current.spaces) and all(
            spaces_compatible(saved[k], current[k]) for k in current.spaces)
    if isinstance(current, spaces.Box):
        return saved.shape == current.shape and saved.dtype == current.dtype
    return saved == current


def _load_any(path: Path):
    """Load an SB3 (or sb3-contrib) model without knowing which algorithm saved it: the
    policy class stored in the zip decides, and each candidate's ``load`` checks it."""
    import stable_baselines3 as sb3

    candidates = [sb3.PPO, sb3.SAC, sb3.TD3, sb3.A2C, sb3.DDPG]
    try:
        import sb3_contrib

        candidates.append(sb3_contrib.TQC)
    except ImportError:
        pass
    errors = []
    # For acting, a model trained with HER needs no replay buffer (and loading one would
    # need the training env): load it with the default buffer class.
    no_her = {"replay_buffer_class": None, "replay_buffer_kwargs": {}}
    for cls in candidates:
        try:
            return cls.load(path, device="cpu", custom_objects=no_her if cls not in (sb3.PPO, sb3.A2C) else None)
        except Exception as err:  # noqa: BLE001 - a wrong class raises many kinds of error
            errors.append(f"{cls.__name__}: {type(err).__name__}")
    raise ValueError(f"{path}: no Stable-Baselines3 algorithm could load it ({'; '.join(errors)})")


def evaluate(env_id: str, policy: str = "planner", episodes: int = 100, seed: int = 1000,
             interpolation: str = "quintic", n_envs: int = 1, video: str | None = None,
             video_episodes: int = 2, progress: bool = True, env_kwargs: dict | None = None) -> dict:
    """Run ``episodes`` episodes and return the statistics (keys of ``arm6r eval --json``)."""
    check_env_id(env_id)
    episodes = integer("episodes", episodes, 1)
    n_envs = integer("n_envs", n_envs, 1)
    kwargs = {"interpolation": interpolation, "timing_info": True, **(env_kwargs or {})}
    env = make_env(env_id, **kwargs)
    pol = load_policy(policy, env, seed)
    env.close()
    if n_envs > 1:
        return _evaluate_vec(env_id, pol, policy, episodes, seed, n_envs, kwargs, progress)
    if video:
        kwargs.update(render_mode="rgb_array", render_width=320, render_height=240)
    env = make_env(env_id, **kwargs)
    from tqdm.auto import tqdm

    stats = _Stats()
    frames = []
    t0 = time.perf_counter()
    for i in tqdm(range(episodes), desc=f"eval {env_id}", disable=not progress, unit="ep"):
        obs, _ = env.reset(seed=seed + i)
        record = video is not None and i < video_episodes
        if record:
            frames.append(env.render())
        ep = _Episode()
        with env.unwrapped.every_control_period(lambda: frames.append(env.render())) if record \
                else contextlib.nullcontext():
            done = False
            while not done:
                action, _ = pol.predict(obs, deterministic=True)
                obs, reward, term, trunc, info = env.step(action)
                ep.add(reward, info)
                done = term or trunc
        stats.add(ep, info)
    wall = time.perf_counter() - t0
    env.close()
    if video and frames:
        _write_video(video, frames, fps=int(round(1.0 / kwargs.get("control_period", 0.05))))
    return stats.report(env_id, policy, wall)


def _evaluate_vec(env_id, pol, policy_name, episodes, seed, n_envs, kwargs, progress):
    from tqdm.auto import tqdm

    from arm6r_gym.agents.vec import ReportingSubprocVecEnv

    venv = ReportingSubprocVecEnv([functools.partial(make_env, env_id, **kwargs) for _ in range(n_envs)],
                                  start_method="spawn")
    try:
        venv.seed(seed)
        obs = venv.reset()
        stats = _Stats()
        running = [_Episode() for _ in range(n_envs)]
        t0 = time.perf_counter()
        bar = tqdm(total=episodes, desc=f"eval {env_id}", disable=not progress, unit="ep")
        while stats.n < episodes:
            actions, _ = pol.predict(obs, deterministic=True)
            obs, rewards, dones, infos = venv.step(actions)
            for k in range(n_envs):
                running[k].add(rewards[k], infos[k])
                if dones[k]:
                    if stats.n < episodes:
                        stats.add(running[k], infos[k])
                        bar.update(1)
                    running[k] = _Episode()
        bar.close()
    finally:
        venv.close()
    return stats.report(env_id, policy_name, time.perf_counter() - t0)


class _Episode:
    def __init__(self):
        self.ret = 0.0
        self.length = 0
        self.ik_failures = 0
        self.sim_time = 0.0
        self.planning = 0.0
        self.closest = math.inf        # m, hand to ball
        self.held = False
        self.lift = -math.inf          # m, highest ball above its spawn

    def add(self, reward, info):
        self.closest = min(self.closest, float(info.get("hand_ball_distance", math.inf)))
        self.held = self.held or bool(info.get("ball_held", False))
        self.lift = max(self.lift, float(info.get("ball_lift", -math.inf)))
        self.ret += float(reward)
        self.length += 1
        self.ik_failures += int(bool(info.get("ik_failed", False)))
        self.sim_time += float(info.get("sim_time", 0.0))
        self.planning += float(info.get("planning_time", 0.0))


class _Stats:
    def __init__(self):
        self.episodes: list[_Episode] = []
        self.success: list[bool] = []

    @property
    def n(self):
        return len(self.episodes)

    def add(self, ep: _Episode, last_info: dict):
        self.episodes.append(ep)
        self.success.append(bool(last_info.get("is_success", False)))

    def report(self, env_id, policy, wall) -> dict:
        n, k = self.n, int(sum(self.success))
        eps = self.episodes
        decisions = sum(e.length for e in eps)
        return {
            "env_id": env_id, "policy": policy, "episodes": n,
            "success_rate": k / n, "success_ci95": list(wilson_interval(k, n)),
            "mean_return": float(np.mean([e.ret for e in eps])),
            "mean_length": float(np.mean([e.length for e in eps])),
            "mean_decisions": decisions / n,
            "ik_failures_per_episode": float(np.mean([e.ik_failures for e in eps])),
            "mean_planning_time_s": sum(e.planning for e in eps) / max(decisions, 1),
            "wall_time_s": wall, "sim_time_s": float(sum(e.sim_time for e in eps)),
            "stages": {name: float(np.mean([passed(e) for e in eps])) for name, passed in STAGES.items()},
        }


#: The stages of a grasp, each a test of one episode: the hand came within 2 cm of the ball,
#: both pads touched it, it rose 5 cm (success needs 10 cm ± 3 cm).
STAGES = {"reached": lambda e: e.closest <= 0.02, "held": lambda e: e.held,
          "lifted": lambda e: e.lift >= 0.05}


def format_report(r: dict) -> str:
    """The table ``arm6r eval`` prints."""
    lo, hi = r["success_ci95"]
    rows = [
        ("env", r["env_id"]), ("policy", r["policy"]), ("episodes", r["episodes"]),
        ("success rate", f"{100 * r['success_rate']:.1f}%  (95% CI {100 * lo:.1f}-{100 * hi:.1f}%)"),
        ("mean return", f"{r['mean_return']:.3f}"),
        ("mean episode length (agent decisions)", f"{r['mean_length']:.2f}"),
        ("IK failures per episode", f"{r['ik_failures_per_episode']:.3f}"),
        ("reached / held / lifted 5 cm", " / ".join(f"{100 * r['stages'][k]:.0f}%" for k in STAGES)),
        ("mean planning time per decision", f"{1e3 * r['mean_planning_time_s']:.3f} ms"),
        ("simulated time", f"{r['sim_time_s']:.1f} s"),
        ("wall time", f"{r['wall_time_s']:.1f} s"),
    ]
    w = max(len(a) for a, _ in rows)
    return "\n".join(f"{a:<{w}}  {b}" for a, b in rows)


def _write_video(path: str, frames: list[np.ndarray], fps: int = 20) -> None:
    import imageio.v2 as imageio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path, suffix=path.suffix.lower()) as tmp:
        if path.suffix.lower() == ".gif":
            imageio.mimsave(tmp, frames[::2], duration=2.0 / fps, loop=0)
        else:
            imageio.mimsave(tmp, frames, fps=fps, macro_block_size=8)


def write_json(report: dict, path: str | Path) -> None:
    atomic_write_text(path, json.dumps(report, indent=2) + "\n")
