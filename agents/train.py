"""Training with Stable-Baselines3: one YAML per algorithm keyed by env id, a run folder that
records everything needed to repeat the run, periodic evaluation, checkpoints, resuming.

Run folder layout::

    RUN/config.yml      the resolved hyperparameters (after --hp overrides)
    RUN/args.yml        the arguments of this call
    RUN/command.txt     the exact command line
    RUN/progress.csv    SB3's CSV log (and TensorBoard events in RUN/tb/)
    RUN/eval/           evaluations.npz, with success rates (SB3 EvalCallback)
    RUN/checkpoints/    periodic model (and replay buffer) checkpoints
    RUN/best_model.zip  best mean evaluation reward
    RUN/model.zip       the final model
"""

from __future__ import annotations

import difflib
import json
import shlex
import shutil
import sys
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
import yaml
from arm6r_gym.envs import ENV_IDS

__all__ = ["ALGOS", "TrainArgs", "check_env_id", "load_hyperparams", "make_env", "train"]

ALGOS = ("ppo", "sac", "td3", "tqc")
_TRAINER_KEYS = {"n_timesteps", "n_envs", "vec_env", "her", "env_kwargs", "eval_freq",
                 "eval_episodes", "max_minutes"}


def check_env_id(env_id: str) -> str:
    """Return ``env_id`` if registered, else raise ValueError suggesting the nearest id."""
    if env_id in ENV_IDS:
        return env_id
    near = difflib.get_close_matches(env_id, ENV_IDS, n=1, cutoff=0.0)
    raise ValueError(f"unknown env id {env_id!r}; did you mean {near[0]!r}?")


def make_env(env_id: str, **kwargs):
    """Importable factory (SubprocVecEnv workers import arm6r_gym, registering the ids)."""
    import gymnasium as gym

    import arm6r_gym  # noqa: F401

    return gym.make(env_id, **kwargs)


def algo_class(algo: str):
    import stable_baselines3 as sb3

    if algo == "tqc":
        try:
            from sb3_contrib import TQC
        except ImportError:
            raise ImportError("TQC needs the optional extra: pip install 'arm6r-gym[contrib]'") from None
        return TQC
    try:
        return {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[algo]
    except KeyError:
        raise ValueError(f"unknown algorithm {algo!r}; choose from {', '.join(ALGOS)}") from None


def load_hyperparams(algo: str, env_id: str, path: str | Path | None = None) -> dict:
    """The YAML entry for ``env_id`` in ``configs/train/<algo>.yml`` (or ``path``)."""
    if path is None:
        path = Path(str(resources.files("arm6r_gym.configs") / "train" / f"{algo}.yml"))
    data = yaml.safe_load(Path(path).read_text())
    if env_id not in data:
        raise ValueError(f"{path}: no entry for {env_id!r} (has: {', '.join(k for k in data if 'v0' in k)})")
    return dict(data[env_id])


def parse_overrides(pairs: list[str]) -> dict:
    """``["key=value", ...]`` with YAML-typed values (``learning_rate=3e-4``, ``her=null``)."""
    out = {}
    for pair in pairs:
        if "=" not in pair:
            raise ValueError(f"--hp expects key=value, got {pair!r}")
        key, value = pair.split("=", 1)
        parsed = yaml.safe_load(value)
        if isinstance(parsed, str):                   # YAML 1.1 reads "3e-4" as a string
            try:
                parsed = float(parsed)
            except ValueError:
                pass
        out[key.strip()] = parsed
    return out


@dataclass
class TrainArgs:
    """Arguments of :func:`train` (the ``arm6r train`` flags)."""

    env: str = "Arm6RBallGraspViaPoint-v0"
    algo: str = "sac"
    out: str = ""
    timesteps: int | None = None
    seed: int = 0
    n_envs: int | None = None
    hp: list[str] = field(default_factory=list)
    interpolation: str = "quintic"
    max_minutes: float | None = None
    force: bool = False
    resume: bool = False
    progress: bool = True
    checkpoint_freq: int = 10_000
    config: str | None = None
    device: str = "cpu"
    threads: int = 1


def _prepare_run_dir(args: TrainArgs) -> Path:
    run = Path(args.out or f"runs/{args.algo}_{args.env}_s{args.seed}")
    if run.exists() and any(run.iterdir()) and not args.resume:
        if not args.force:
            raise FileExistsError(f"run folder {run} exists; pass --force to overwrite it or "
                                  "--resume to continue from its last checkpoint")
        shutil.rmtree(run)
    if args.resume and not (run / "checkpoints").is_dir():
        raise FileNotFoundError(f"--resume: no checkpoints in {run}")
    run.mkdir(parents=True, exist_ok=True)
    return run


def _make_vec_env(env_id, n_envs, vec_env, seed, env_kwargs):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    cls = SubprocVecEnv if vec_env == "subproc" and n_envs > 1 else DummyVecEnv
    kwargs = {"start_method": "spawn"} if cls is SubprocVecEnv else None
    return make_vec_env(make_env, n_envs=n_envs, seed=seed, vec_env_cls=cls, vec_env_kwargs=kwargs,
                        env_kwargs={"env_id": env_id, **env_kwargs})


class _WallClockLimit:
    """An SB3 callback factory: stop training after ``minutes`` of wall time."""

    @staticmethod
    def make(minutes: float):
        from stable_baselines3.common.callbacks import BaseCallback

        class WallClockLimit(BaseCallback):
            def _on_training_start(self):
                self.t0 = time.perf_counter()

            def _on_step(self) -> bool:
                return (time.perf_counter() - self.t0) < 60.0 * minutes

        return WallClockLimit()


def _algo_kwargs(hp: dict, env, algo: str) -> dict:
    from stable_baselines3 import HerReplayBuffer
    from stable_baselines3.common.noise import NormalActionNoise

    kwargs = {k: v for k, v in hp.items() if k not in _TRAINER_KEYS}
    noise = kwargs.pop("action_noise", None)
    if noise:
        n = env.action_space.shape[0]
        kwargs["action_noise"] = NormalActionNoise(np.zeros(n), noise.get("sigma", 0.1) * np.ones(n))
    if hp.get("her"):
        if algo == "ppo":
            raise ValueError("HER needs an off-policy algorithm (sac, td3, tqc), not ppo")
        kwargs["replay_buffer_class"] = HerReplayBuffer
        kwargs["replay_buffer_kwargs"] = dict(hp["her"])
    return kwargs


def train(args: TrainArgs, argv: list[str] | None = None) -> Path:
    """Train, evaluate periodically, checkpoint; returns the run folder."""
    import torch
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.logger import configure

    check_env_id(args.env)
    torch.set_num_threads(args.threads)
    cls = algo_class(args.algo)
    hp = load_hyperparams(args.algo, args.env, args.config)
    hp.update(parse_overrides(args.hp))
    if args.timesteps is not None:
        hp["n_timesteps"] = args.timesteps
    if args.n_envs is not None:
        hp["n_envs"] = args.n_envs
    if args.max_minutes is not None:
        hp["max_minutes"] = args.max_minutes
    env_kwargs = {"interpolation": args.interpolation, **hp.get("env_kwargs", {})}
    run = _prepare_run_dir(args)
    (run / "config.yml").write_text(yaml.safe_dump({"env_id": args.env, "algo": args.algo, **hp},
                                                   sort_keys=False))
    (run / "args.yml").write_text(yaml.safe_dump(vars(args), sort_keys=False))
    (run / "command.txt").write_text(shlex.join(argv if argv is not None else sys.argv) + "\n")

    env = _make_vec_env(args.env, int(hp.get("n_envs", 1)), hp.get("vec_env", "dummy"), args.seed, env_kwargs)
    eval_env = _make_vec_env(args.env, 1, "dummy", args.seed + 10_000, env_kwargs)
    checkpoints = sorted((run / "checkpoints").glob("model_*_steps.zip"),
                         key=lambda p: int(p.stem.split("_")[1])) if args.resume else []
    if checkpoints:
        model = cls.load(checkpoints[-1], env=env, device=args.device)
        buffer = checkpoints[-1].with_name(checkpoints[-1].stem.replace("model", "model_replay_buffer") + ".pkl")
        if buffer.exists() and hasattr(model, "load_replay_buffer"):
            model.load_replay_buffer(buffer)
    else:
        model = cls(env=env, seed=args.seed, verbose=0, device=args.device, **_algo_kwargs(hp, env, args.algo))
    model.set_logger(configure(str(run), ["stdout", "csv", "tensorboard"]))

    n_envs = int(hp.get("n_envs", 1))
    callbacks = [
        CheckpointCallback(save_freq=max(1, args.checkpoint_freq // n_envs), save_path=str(run / "checkpoints"),
                           name_prefix="model", save_replay_buffer=hasattr(model, "replay_buffer")),
        EvalCallback(eval_env, n_eval_episodes=int(hp.get("eval_episodes", 30)),
                     eval_freq=max(1, int(hp.get("eval_freq", 5000)) // n_envs),
                     log_path=str(run / "eval"), best_model_save_path=str(run), deterministic=True),
    ]
    if hp.get("max_minutes"):
        callbacks.append(_WallClockLimit.make(float(hp["max_minutes"])))
    t0 = time.perf_counter()
    model.learn(total_timesteps=int(hp["n_timesteps"]), callback=CallbackList(callbacks),
                progress_bar=args.progress, reset_num_timesteps=not checkpoints)
    model.save(run / "model.zip")
    summary = {"env_id": args.env, "algo": args.algo, "timesteps": int(model.num_timesteps),
               "wall_time_s": time.perf_counter() - t0, "seed": args.seed}
    (run / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    env.close()
    eval_env.close()
    return run
