"""Training with Stable-Baselines3: ``arm6r train``'s arguments (:class:`TrainArgs`) and the
loop that ties the parts together (:func:`train`): hyperparameters
(:mod:`~arm6r_gym.agents.hyperparams`), the run folder that records everything needed to
repeat the run (:mod:`~arm6r_gym.agents.run_folder`), planner demonstrations
(:mod:`~arm6r_gym.agents.demos`), periodic evaluation and checkpoints
(:mod:`~arm6r_gym.agents.callbacks`).

``--resume`` continues to ``--timesteps`` (and ``--max-minutes``) in total from the newest
checkpoint that loads (a damaged one is skipped, with a warning), after cutting the logs
back to that checkpoint's step; it takes the command as given (what it leaves out comes from
the run folder, what it gives must equal the run's values: see
:func:`~arm6r_gym.agents.run_folder.resolve_call`); ``--resume-or-start`` resumes where there
is a checkpoint and starts otherwise, so a requeued job can rerun one command. It refuses to
go on without the replay buffer an off-policy checkpoint needs unless ``allow_empty_buffer``.
``--force`` removes only a run folder this trainer made. The trainer holds the run folder's
lock (:func:`arm6r_gym.files.hold_lock`) while it runs: a second trainer into the same folder
stops at once, naming this one's PID.

SIGINT (Ctrl-C) and SIGTERM (what Slurm and Kubernetes send) stop training at the next step:
the model, a checkpoint with its replay buffer and summary.json are saved (atomically, as
always), one line says where it stopped and the command that resumes it, and
:class:`~arm6r_gym.agents.evaluate.Interrupted` carries the exit code (130, 143). A second
signal stops at once, still saving what can be saved.
"""

from __future__ import annotations

import contextlib
import dataclasses
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from arm6r_gym.agents.demos import add_demonstrations, check_dataset_source
from arm6r_gym.agents.evaluate import Interrupted, SignalStop, check_seed, children_ignore_sigint
from arm6r_gym.agents.hyperparams import (
    JAX_ALGOS,
    algo_class,
    algo_kwargs,
    check_max_minutes,
    one_xla_thread,
    resolve_hyperparams,
)
from arm6r_gym.agents.run_folder import (
    check_run_dir,
    load_checkpoint,
    prepare_run_dir,
    record_call,
    resolve_call,
    resume_command,
    resumed_wall_time,
    run_folder,
    save_model,
    truncate_logs,
    write_summary,
)
from arm6r_gym.agents.trained_on import describe_vec, record
from arm6r_gym.envs.make import check_env_id
from arm6r_gym.files import check_run_folder_removable, hold_lock

__all__ = ["TrainArgs", "train"]


@dataclass
class TrainArgs:
    """Arguments of :func:`train` (the ``arm6r train`` flags). ``env``, ``algo``, ``seed`` and
    ``interpolation`` left at None are "not given": a new run takes the defaults
    (:data:`~arm6r_gym.agents.run_folder.ARG_DEFAULTS`: Arm6RBallGraspViaPoint-v0, sac, 0,
    quintic), a resume the run's own values."""

    env: str | None = None
    algo: str | None = None
    out: str = ""
    timesteps: int | None = None
    seed: int | None = None
    n_envs: int | None = None
    hp: list[str] = field(default_factory=list)
    interpolation: str | None = None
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
    resume_or_start: bool = False
    #: a robot preset (``robot=`` of the envs; None: the env_kwargs' or the source's arm)
    robot: str | None = None


def train(args: TrainArgs, argv: list[str] | None = None) -> Path:
    """Train, evaluate periodically, checkpoint; returns the run folder. Raises
    :class:`~arm6r_gym.agents.evaluate.Interrupted` after saving when SIGINT or SIGTERM
    stopped it (handled in the main thread only)."""
    if args.resume and args.resume_or_start:
        raise ValueError("--resume and --resume-or-start: pick one")
    if (args.resume or args.resume_or_start) and args.force:
        raise ValueError(f"{'--resume' if args.resume else '--resume-or-start'} and --force contradict each other: "
                         "pick one")
    if args.seed is not None:
        check_seed(args.seed)
    check_max_minutes("--max-minutes", args.max_minutes)
    run = run_folder(args)
    if args.force and run.is_dir() and any(run.iterdir()):
        check_run_folder_removable(run)          # what --force may never remove, before even its lock
    argv = list(argv if argv is not None else sys.argv)
    new_folder = not run.exists()
    with SignalStop(mode="raise") as stop:
        try:
            stop.check()                         # a signal of the command's first moment
            with contextlib.ExitStack() as held:
                try:
                    held.enter_context(hold_lock(run, "run folder"))
                except OSError:                  # no lock there: say why the folder is refused, if it is
                    check_run_dir(args)
                    raise
                try:
                    return _train(args, argv, stop)
                except BaseException:
                    # refused or stopped before it recorded anything (a demos_dataset of another env, a
                    # signal during the demonstrations): the folder this call made goes again
                    if new_folder and run.is_dir() and not any(run.iterdir()):
                        run.rmdir()
                    raise
        except KeyboardInterrupt:
            if stop.signum is None:
                raise
            raise Interrupted(stop.signum, f"interrupted by {stop.name} before training started; nothing "
                                           f"to save; run the same command again") from None


def _env_kwargs(given_interpolation: str | None, args: TrainArgs, hp: dict) -> dict:
    """The envs' keywords: the run's env_kwargs with the interpolation, which --interpolation
    (if given) and env_kwargs (if it names one) may not contradict."""
    kwargs = dict(hp.get("env_kwargs") or {})
    named = kwargs.get("interpolation")
    if given_interpolation is not None and named is not None and named != given_interpolation:
        raise ValueError(f"env_kwargs interpolation {named!r} (from --hp or the config) contradicts --interpolation "
                         f"{given_interpolation!r}: give the interpolation once")
    robot = kwargs.get("robot")
    if args.robot is not None and robot is not None and robot != args.robot:
        raise ValueError(f"env_kwargs robot {robot!r} (from --hp or the config) contradicts --robot {args.robot!r}: "
                         "give the robot once")
    if args.robot is not None:
        kwargs["robot"] = args.robot
    return {**kwargs, "interpolation": named or args.interpolation}


def _eval_env(model, env_id: str, seed: int, env_kwargs: dict):
    """The periodic evaluation's env, in the layout the model trains on: SB3 moves an image's
    channels first (``VecTransposeImage``) in the training env, so here too."""
    from stable_baselines3.common.vec_env import VecTransposeImage

    from arm6r_gym.agents.vec import build_vec_env

    env = build_vec_env(env_id, 1, "dummy", seed, env_kwargs)
    return VecTransposeImage(env) if isinstance(model.get_env(), VecTransposeImage) else env


def _train(given: TrainArgs, argv: list[str], stop: SignalStop) -> Path:
    import torch
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.logger import Logger

    from arm6r_gym.agents.callbacks import (
        AppendingCSV,
        AtomicCheckpoint,
        ResumableEval,
        ResumingTensorBoard,
        RobotTime,
        RunClock,
        StderrProgress,
        StderrTable,
        StopOnSignal,
        WallClockLimit,
        checkpoint_clock,
        checkpoint_steps,
        record_wall_time,
        save_checkpoint,
    )
    from arm6r_gym.agents.vec import build_vec_env, n_envs_note

    args = resolve_call(given)
    check_env_id(args.env)
    if args.algo in JAX_ALGOS and args.threads == 1:
        one_xla_thread()
    cls = algo_class(args.algo)
    run = check_run_dir(args)
    hp = resolve_hyperparams(args, cls, run)
    env_kwargs = _env_kwargs(given.interpolation, args, hp)
    args = dataclasses.replace(args, interpolation=env_kwargs["interpolation"])
    # another env's demos_dataset is refused before the run folder is made or a demonstration recorded
    check_dataset_source(None if args.resume else hp.get("demos_dataset"), args.env, env_kwargs)
    run = prepare_run_dir(args)
    torch.set_num_threads(args.threads)
    n_envs = int(hp.get("n_envs", 1))
    n_envs_note(args.env, n_envs, file=sys.stderr)   # where more envs cost instead of helping, one line
    with children_ignore_sigint():
        env = build_vec_env(args.env, n_envs, hp.get("vec_env", "dummy"), args.seed, env_kwargs)
    eval_env = logger = None
    demo = {}
    purge_step = None
    try:
        if args.resume:
            model, checkpoint = load_checkpoint(cls, run, env, args)
            purge_step = checkpoint_steps(checkpoint)
            spent = resumed_wall_time(run, checkpoint)
            truncate_logs(run, purge_step)
            print(f"arm6r train: resuming {run} from {checkpoint.name} ({model.num_timesteps} of "
                  f"{hp['n_timesteps']} steps)", file=sys.stderr)
        else:
            model = cls(env=env, seed=args.seed, verbose=0, device=args.device, **algo_kwargs(hp, env, args.algo))
            if hp.get("demos"):
                t_demo = time.perf_counter()
                added = add_demonstrations(model, env, int(hp["demos"]), args.env, env_kwargs, seed=args.seed,
                                           progress=args.progress)
                demo = {"demo_transitions": added["transitions"], "demo_time_s": time.perf_counter() - t_demo}
                print(f"arm6r train: {added['transitions']} transitions of {hp['demos']} planner episodes in the "
                      "replay buffer" + (f" ({added['left_out']} left out: the {n_envs} env slots run out together)"
                                         if added["left_out"] else ""), file=sys.stderr)
            if hp.get("demos_dataset"):
                from arm6r_gym.agents.demos import add_dataset_demonstrations

                t_demo = time.perf_counter()
                added = add_dataset_demonstrations(model, env, hp["demos_dataset"], args.env, env_kwargs)
                demo = {"demo_transitions": demo.get("demo_transitions", 0) + added["transitions"],
                        "demo_time_s": demo.get("demo_time_s", 0.0) + time.perf_counter() - t_demo,
                        "dataset_transitions": added["transitions"]}
                print(f"arm6r train: {added['transitions']} transitions of {added['episodes']} episodes of the "
                      f"dataset {hp['demos_dataset']} in the replay buffer"
                      + (f" ({added['left_out']} left out: the {n_envs} env slots run out together)"
                         if added["left_out"] else ""), file=sys.stderr)
        # the run's wall time: its budget and summary.json's
        # (with the seconds the evaluations took and the robot's simulated seconds, where the
        # checkpoint a resume starts from recorded them)
        readings = checkpoint_clock(checkpoint) if args.resume else {}
        clock = RunClock(spent if args.resume else demo.get("demo_time_s", 0.0),
                         eval_s=readings.get("eval_time_s", 0.0), robot_s=readings.get("robot_time_s", 0.0))
        # env id, robot, arm and space options, saved in every zip: eval and dataset check them
        record(model, describe_vec(env, args.env, env_kwargs))
        stop.check()                                    # a stop requested during the demonstrations
        record_call(run, args, hp, argv)
        stop.mode = "flag"                              # from here a signal saves the model
        progress = None
        try:
            with children_ignore_sigint():
                eval_env = _eval_env(model, args.env, args.seed + 10_000, env_kwargs)
            logger = Logger(str(run), [AppendingCSV(run / "progress.csv"), StderrTable(args.log_every),
                                       ResumingTensorBoard(str(run / "tb"), purge_step)])
            model.set_logger(logger)
            callbacks = [
                StopOnSignal(stop),
                RobotTime(clock),
                AtomicCheckpoint(max(1, args.checkpoint_freq // n_envs), run / "checkpoints", clock=clock),
                ResumableEval(eval_env, run, clock=clock, n_eval_episodes=int(hp.get("eval_episodes", 30)),
                              eval_freq=max(1, int(hp.get("eval_freq", 5000)) // n_envs), deterministic=True),
            ]
            if hp.get("max_minutes"):
                # the budget is the run's total, as --timesteps is: a resume gets what its
                # checkpoint left
                callbacks.append(WallClockLimit(float(hp["max_minutes"]), clock))
            progress = StderrProgress(int(hp["n_timesteps"])) if args.progress else None
            if progress is not None:
                callbacks.append(progress)
            remaining = int(hp["n_timesteps"]) - int(model.num_timesteps)
            clock.start()
            if remaining > 0 and not stop.signum:
                model.learn(total_timesteps=remaining, callback=CallbackList(callbacks),
                            reset_num_timesteps=not args.resume)
        except (KeyboardInterrupt, Exception):
            # a second signal, or an env worker the same signal ended: save what there is
            if not stop.signum:
                raise
        stop.mode = "hold"                              # the saves below are not cut short
        signum, name = stop.signum, stop.name           # a signal from here on lets the run end
        if progress is not None and getattr(progress, "bar", None) is not None:
            progress.bar.close()
        steps = int(model.num_timesteps)
        checkpoints = run / "checkpoints"
        saved = checkpoints / f"model_{steps}_steps.zip"
        wall = clock.seconds()                          # the checkpoint's and the summary's
        if signum or not saved.exists():
            # the end (or the interruption) as a checkpoint too: a resume goes on from exactly here
            saved = save_checkpoint(model, checkpoints, wall_time_s=wall, clock=clock)
        else:                                           # the periodic one at the last step: the call's end
            record_wall_time(saved, wall, clock.eval_s, clock.robot_s)
        save_model(run, model)
        write_summary(run, args, steps, wall, demo, interrupted=name or None,
                      clock={"eval_time_s": clock.eval_s, "robot_time_s": clock.robot_s})
        if signum:
            raise Interrupted(signum, f"interrupted by {name} at {steps} steps; saved {run / 'model.zip'} and "
                                      f"{saved}; resume with {resume_command(argv)}")
    finally:
        if logger is not None:
            logger.close()                              # progress.csv and the TensorBoard file
        env.close()
        if eval_env is not None:
            eval_env.close()
    return run
