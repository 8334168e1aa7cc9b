"""Training with Stable-Baselines3: one YAML per algorithm keyed by env id, a run folder that
records everything needed to repeat the run, periodic evaluation, checkpoints, resuming.

Run folder layout::

    RUN/config.yml      the resolved hyperparameters (after --hp overrides); a resume reads it
    RUN/args.yml        the arguments of the first call (RUN/resumes.yml: those of each resume)
    RUN/command.txt     the exact command lines, one per call
    RUN/progress.csv    SB3's CSV log, appended across resumes (TensorBoard events in RUN/tb/)
    RUN/eval/           evaluations.npz, with success rates, appended across resumes
    RUN/checkpoints/    periodic model and replay buffer checkpoints
    RUN/best_model.zip  best mean evaluation reward, across resumes
    RUN/model.zip       the final model; RUN/summary.json what the run did

Nothing in it is ever half-written: every file is written to a temporary name and renamed
(:mod:`arm6r_gym.files`), so a kill or a full disk leaves the previous version. ``--resume``
continues to ``--timesteps`` (and ``--max-minutes``) in total from the newest checkpoint that loads (a damaged one
is skipped, with a warning); it refuses to go on without the replay buffer an off-policy
checkpoint needs unless ``allow_empty_buffer``. ``--force`` removes only a run folder this
trainer made (:func:`arm6r_gym.files.remove_run_folder`).
"""

from __future__ import annotations

import difflib
import json
import shlex
import sys
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
import yaml

from arm6r_gym.envs import ENV_IDS
from arm6r_gym.files import atomic_path, atomic_write_text, remove_run_folder
from arm6r_gym.yamlfile import load_yaml, short

__all__ = ["ALGOS", "TrainArgs", "check_env_id", "load_hyperparams", "make_env", "train"]

ALGOS = ("ppo", "sac", "td3", "tqc")
_TRAINER_KEYS = {"n_timesteps", "n_envs", "vec_env", "her", "env_kwargs", "eval_freq",
                 "eval_episodes", "max_minutes", "env_id", "algo", "demos"}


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
    data = load_yaml(path, "hyperparameter file", allow_aliases=True)
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping of env ids to hyperparameters")
    if env_id not in data:
        raise ValueError(f"{path}: no entry for {env_id!r} (has: {', '.join(k for k in data if 'v0' in k)})")
    if not isinstance(data[env_id], dict):
        raise ValueError(f"{path}: entry {env_id!r}: expected a mapping, got {short(data[env_id])}")
    return dict(data[env_id])


def check_hyperparams(cls, hp: dict, source: str, env_id: str) -> None:
    """Every key of ``hp`` is a keyword of the algorithm ``cls`` or one the trainer reads;
    else ValueError naming the source, the env id and the key (with the nearest known one)."""
    import inspect

    known = set(inspect.signature(cls.__init__).parameters) - {"self", "env", "_init_setup_model"}
    known |= _TRAINER_KEYS | {"policy", "action_noise"}
    for key in hp:
        if key not in known:
            near = difflib.get_close_matches(str(key), sorted(known), n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise ValueError(f"{source}: {env_id}: unknown hyperparameter {short(key)} for "
                             f"{cls.__name__}{hint}")


def parse_overrides(pairs: list[str]) -> dict:
    """``["key=value", ...]`` with YAML-typed values (``learning_rate=3e-4``, ``her=null``)."""
    out = {}
    for pair in pairs:
        if "=" not in pair:
            raise ValueError(f"--hp expects key=value, got {pair!r}")
        key, value = pair.split("=", 1)
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError as err:
            raise ValueError(f"--hp {short(pair)}: not a YAML value ({' '.join(str(err).split())[:120]})") from None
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
    allow_empty_buffer: bool = False
    progress: bool = True
    checkpoint_freq: int = 10_000
    log_every: int = 5_000
    config: str | None = None
    device: str = "cpu"
    threads: int = 1


def _run_folder(args: TrainArgs) -> Path:
    return Path(args.out or f"runs/{args.algo}_{args.env}_s{args.seed}")


def _resolve_hyperparams(args: TrainArgs, cls) -> dict:
    """The run's hyperparameters, checked, before anything is written: from the YAML (plus
    ``--hp``) for a new run, from the run folder's own config.yml for a resume."""
    run = _run_folder(args)
    if args.resume:
        if args.hp:
            raise ValueError("--resume continues the run's own config.yml; --hp cannot change it")
        source = str(run / "config.yml")
        hp = load_yaml(source, "run config", allow_aliases=False)
        if not isinstance(hp, dict):
            raise ValueError(f"{source}: expected a mapping")
        for key, want in (("env_id", args.env), ("algo", args.algo)):
            if hp.get(key) != want:
                raise ValueError(f"{source}: the run was made with {key} {hp.get(key)!r}, not {want!r}")
        hp = {k: v for k, v in hp.items() if k not in ("env_id", "algo")}
    else:
        source = args.config or f"configs/train/{args.algo}.yml"
        hp = load_hyperparams(args.algo, args.env, args.config)
        check_hyperparams(cls, hp, source, args.env)
        overrides = parse_overrides(args.hp)
        check_hyperparams(cls, overrides, "--hp", args.env)
        hp.update(overrides)
        if args.n_envs is not None:
            hp["n_envs"] = args.n_envs
    if args.timesteps is not None:
        hp["n_timesteps"] = args.timesteps
    if args.max_minutes is not None:
        hp["max_minutes"] = args.max_minutes
    if not isinstance(hp.get("n_timesteps"), int) or hp["n_timesteps"] < 1:
        raise ValueError(f"{source}: n_timesteps must be a positive integer, got {short(hp.get('n_timesteps'))}")
    if not isinstance(hp.get("env_kwargs", {}), dict):
        raise ValueError(f"{source}: env_kwargs must be a mapping, got {short(hp.get('env_kwargs'))}")
    demos = hp.get("demos", 0)
    if isinstance(demos, bool) or not isinstance(demos, int) or not 0 <= demos <= 10_000:
        raise ValueError(f"{source}: demos must be an integer in [0, 10000], got {short(demos)}")
    if demos and args.algo == "ppo":
        raise ValueError(f"{source}: demos fill a replay buffer: they need sac, td3 or tqc, not ppo")
    return hp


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


def _prepare_run_dir(args: TrainArgs) -> Path:
    run = _run_folder(args)
    if args.resume and args.force:
        raise ValueError("--resume and --force contradict each other: pick one")
    if args.resume:
        if not (run / "config.yml").is_file():
            raise FileNotFoundError(f"--resume: {run} is not a run folder (no config.yml)")
        return run
    if run.exists() and not run.is_dir():
        raise FileExistsError(f"{run} exists and is not a folder")
    if run.exists() and any(run.iterdir()):
        if not args.force:
            raise FileExistsError(f"run folder {run} exists; pass --force to overwrite it or "
                                  "--resume to continue from its last checkpoint")
        remove_run_folder(run)
    run.mkdir(parents=True, exist_ok=True)
    return run


def _make_vec_env(env_id, n_envs, vec_env, seed, env_kwargs):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv

    from arm6r_gym.agents.vec import ReportingSubprocVecEnv

    cls = ReportingSubprocVecEnv if vec_env == "subproc" and n_envs > 1 else DummyVecEnv
    kwargs = {"start_method": "spawn"} if cls is ReportingSubprocVecEnv else None
    return make_vec_env(make_env, n_envs=n_envs, seed=seed, vec_env_cls=cls, vec_env_kwargs=kwargs,
                        env_kwargs={"env_id": env_id, **env_kwargs})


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


def _load_checkpoint(cls, run: Path, env, args: TrainArgs):
    """The newest checkpoint that loads, with its replay buffer; damaged ones are skipped
    with a warning on stderr. Refuses where none exists or a needed buffer is missing."""
    from arm6r_gym.agents.callbacks import buffer_path, list_checkpoints

    for leftover in (run / "checkpoints").glob(".*.tmp*"):      # temporary files of a killed write
        leftover.unlink()
    checkpoints = list_checkpoints(run / "checkpoints")
    if not checkpoints:
        raise FileNotFoundError(f"--resume: no checkpoint in {run / 'checkpoints'} (nothing to resume; "
                                "start a new run or pass --force)")
    for path in reversed(checkpoints):
        try:
            model = cls.load(path, env=env, device=args.device)
        except Exception as err:  # noqa: BLE001 - a damaged zip raises many kinds of error
            print(f"arm6r train: warning: checkpoint {path.name} is damaged ({type(err).__name__}); "
                  "trying the previous one", file=sys.stderr)
            continue
        if getattr(model, "replay_buffer", None) is not None:
            buffer = buffer_path(path)
            if not buffer.exists():
                if not args.allow_empty_buffer:
                    raise FileNotFoundError(f"--resume: {buffer} is missing, so the replay buffer would "
                                            "start empty; pass --allow-empty-buffer to go on anyway")
                # refill for learning_starts steps before updates resume (HER cannot sample
                # an empty buffer, and updates on a handful of transitions overfit them)
                model.learning_starts = model.num_timesteps + model.learning_starts
                print(f"arm6r train: warning: resuming {path.name} with an empty replay buffer; "
                      f"updates wait until step {model.learning_starts}", file=sys.stderr)
            else:
                try:
                    model.load_replay_buffer(buffer)
                except Exception as err:  # noqa: BLE001
                    print(f"arm6r train: warning: replay buffer {buffer.name} is damaged "
                          f"({type(err).__name__}); trying the previous checkpoint", file=sys.stderr)
                    continue
        return model, path
    raise FileNotFoundError(f"--resume: every checkpoint in {run / 'checkpoints'} is damaged")


def _record_call(run: Path, args: TrainArgs, hp: dict, argv: list[str]) -> None:
    command = shlex.join(argv) + "\n"
    if args.resume:
        with atomic_path(run / "command.txt") as tmp:
            previous = (run / "command.txt").read_text() if (run / "command.txt").exists() else ""
            tmp.write_text(previous + command)
        resumes = load_yaml(run / "resumes.yml", "resume log") if (run / "resumes.yml").exists() else []
        atomic_write_text(run / "resumes.yml", yaml.safe_dump([*resumes, vars(args)], sort_keys=False))
        return
    atomic_write_text(run / "config.yml", yaml.safe_dump({"env_id": args.env, "algo": args.algo, **hp},
                                                          sort_keys=False))
    atomic_write_text(run / "args.yml", yaml.safe_dump(vars(args), sort_keys=False))
    atomic_write_text(run / "command.txt", command)


def _recorded_wall_time(run: Path) -> float:
    """Wall seconds the run's finished calls recorded in summary.json (0 if none)."""
    try:
        return float(json.loads((run / "summary.json").read_text()).get("wall_time_s", 0.0))
    except (OSError, ValueError):
        return 0.0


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

    check_env_id(args.env)
    cls = algo_class(args.algo)
    hp = _resolve_hyperparams(args, cls)
    run = _prepare_run_dir(args)
    torch.set_num_threads(args.threads)
    env_kwargs = {"interpolation": args.interpolation, **hp.get("env_kwargs", {})}
    n_envs = int(hp.get("n_envs", 1))
    env = _make_vec_env(args.env, n_envs, hp.get("vec_env", "dummy"), args.seed, env_kwargs)
    eval_env = logger = None
    demo = {}
    try:
        if args.resume:
            model, checkpoint = _load_checkpoint(cls, run, env, args)
            print(f"arm6r train: resuming {run} from {checkpoint.name} ({model.num_timesteps} of "
                  f"{hp['n_timesteps']} steps)", file=sys.stderr)
        else:
            model = cls(env=env, seed=args.seed, verbose=0, device=args.device, **_algo_kwargs(hp, env, args.algo))
            if hp.get("demos"):
                t_demo = time.perf_counter()
                n = add_demonstrations(model, env, int(hp["demos"]))
                demo = {"demo_transitions": n, "demo_time_s": time.perf_counter() - t_demo}
                print(f"arm6r train: {n} transitions of {hp['demos']} planner episodes in the replay "
                      "buffer", file=sys.stderr)
        _record_call(run, args, hp, argv if argv is not None else sys.argv)
        eval_env = _make_vec_env(args.env, 1, "dummy", args.seed + 10_000, env_kwargs)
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
            spent = _recorded_wall_time(run) if args.resume else demo.get("demo_time_s", 0.0)
            callbacks.append(WallClockLimit(float(hp["max_minutes"]), spent))
        if args.progress:
            callbacks.append(StderrProgress(int(hp["n_timesteps"])))
        remaining = int(hp["n_timesteps"]) - int(model.num_timesteps)
        t0 = time.perf_counter()
        if remaining > 0:
            model.learn(total_timesteps=remaining, callback=CallbackList(callbacks),
                        reset_num_timesteps=not args.resume)
        with atomic_path(run / "model.zip", suffix=".zip") as tmp:
            model.save(tmp)
        previous = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
        # wall time counts the demonstrations too: they are part of what the run cost
        summary = {"env_id": args.env, "algo": args.algo, "timesteps": int(model.num_timesteps),
                   "wall_time_s": (previous.get("wall_time_s", 0.0) + time.perf_counter() - t0
                                   + demo.get("demo_time_s", 0.0)),
                   "seed": args.seed, "resumes": previous.get("resumes", -1) + 1,
                   **{k: previous[k] for k in ("demo_transitions", "demo_time_s") if k in previous}, **demo}
        atomic_write_text(run / "summary.json", json.dumps(summary, indent=2) + "\n")
    finally:
        if logger is not None:
            logger.close()                              # progress.csv and the TensorBoard file
        env.close()
        if eval_env is not None:
            eval_env.close()
    return run
