"""Training with Stable-Baselines3: ``arm6r train``'s arguments (:class:`TrainArgs`) and the
loop that ties the parts together (:func:`train`): hyperparameters
(:mod:`~arm6r_gym.agents.hyperparams`), the run folder that records everything needed to
repeat the run (:mod:`~arm6r_gym.agents.run_folder`), planner demonstrations
(:mod:`~arm6r_gym.agents.demos`), periodic evaluation and checkpoints
(:mod:`~arm6r_gym.agents.callbacks`).

``--resume`` continues to ``--timesteps`` (and ``--max-minutes``) in total from the newest
checkpoint that loads (a damaged one is skipped, with a warning); it refuses to go on without
the replay buffer an off-policy checkpoint needs unless ``allow_empty_buffer``. ``--force``
removes only a run folder this trainer made.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from arm6r_gym.agents.demos import add_demonstrations
from arm6r_gym.agents.hyperparams import algo_class, algo_kwargs, resolve_hyperparams
from arm6r_gym.agents.run_folder import (
    load_checkpoint,
    prepare_run_dir,
    record_call,
    recorded_wall_time,
    run_folder,
    save_model,
    write_summary,
)
from arm6r_gym.envs.make import check_env_id

__all__ = ["TrainArgs", "train"]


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
    allow_empty_buffer: bool = False
    progress: bool = True
    checkpoint_freq: int = 10_000
    log_every: int = 5_000
    config: str | None = None
    device: str = "cpu"
    threads: int = 1


def train(args: TrainArgs, argv: list[str] | None = None) -> Path:
    """Train, evaluate periodically, checkpoint; returns the run folder."""
    import torch
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.logger import Logger, TensorBoardOutputFormat

    from arm6r_gym.agents.callbacks import (
        AppendingCSV,
        AtomicCheckpoint,
        ResumableEval,
        StderrProgress,
        StderrTable,
        WallClockLimit,
    )
    from arm6r_gym.agents.vec import build_vec_env

    check_env_id(args.env)
    cls = algo_class(args.algo)
    hp = resolve_hyperparams(args, cls, run_folder(args))
    run = prepare_run_dir(args)
    torch.set_num_threads(args.threads)
    env_kwargs = {"interpolation": args.interpolation, **hp.get("env_kwargs", {})}
    n_envs = int(hp.get("n_envs", 1))
    env = build_vec_env(args.env, n_envs, hp.get("vec_env", "dummy"), args.seed, env_kwargs)
    eval_env = logger = None
    demo = {}
    try:
        if args.resume:
            model, checkpoint = load_checkpoint(cls, run, env, args)
            print(f"arm6r train: resuming {run} from {checkpoint.name} ({model.num_timesteps} of "
                  f"{hp['n_timesteps']} steps)", file=sys.stderr)
        else:
            model = cls(env=env, seed=args.seed, verbose=0, device=args.device, **algo_kwargs(hp, env, args.algo))
            if hp.get("demos"):
                t_demo = time.perf_counter()
                n = add_demonstrations(model, env, int(hp["demos"]))
                demo = {"demo_transitions": n, "demo_time_s": time.perf_counter() - t_demo}
                print(f"arm6r train: {n} transitions of {hp['demos']} planner episodes in the replay "
                      "buffer", file=sys.stderr)
        record_call(run, args, hp, argv if argv is not None else sys.argv)
        eval_env = build_vec_env(args.env, 1, "dummy", args.seed + 10_000, env_kwargs)
        logger = Logger(str(run), [AppendingCSV(run / "progress.csv"), StderrTable(args.log_every),
                                   TensorBoardOutputFormat(str(run / "tb"))])
        model.set_logger(logger)
        callbacks = [
            AtomicCheckpoint(max(1, args.checkpoint_freq // n_envs), run / "checkpoints"),
            ResumableEval(eval_env, run, n_eval_episodes=int(hp.get("eval_episodes", 30)),
                          eval_freq=max(1, int(hp.get("eval_freq", 5000)) // n_envs), deterministic=True),
        ]
        if hp.get("max_minutes"):
            # the budget is the run's total, as --timesteps is: a resume gets what the earlier
            # calls left (those that finished and wrote summary.json; a killed call's time is lost)
            spent = recorded_wall_time(run) if args.resume else demo.get("demo_time_s", 0.0)
            callbacks.append(WallClockLimit(float(hp["max_minutes"]), spent))
        if args.progress:
            callbacks.append(StderrProgress(int(hp["n_timesteps"])))
        remaining = int(hp["n_timesteps"]) - int(model.num_timesteps)
        t0 = time.perf_counter()
        if remaining > 0:
            model.learn(total_timesteps=remaining, callback=CallbackList(callbacks),
                        reset_num_timesteps=not args.resume)
        save_model(run, model)
        write_summary(run, args, int(model.num_timesteps), time.perf_counter() - t0, demo)
    finally:
        if logger is not None:
            logger.close()                              # progress.csv and the TensorBoard file
        env.close()
        if eval_env is not None:
            eval_env.close()
    return run
