"""The trainer's run folder: made (or reused by a resume), recorded, read back.

Layout::

    RUN/config.yml      the resolved hyperparameters (after --hp overrides); a resume reads it
    RUN/args.yml        the arguments of the first call (RUN/resumes.yml: those of each resume)
    RUN/command.txt     the exact command lines, one per call
    RUN/progress.csv    SB3's CSV log, continued across resumes (TensorBoard events in RUN/tb/)
    RUN/eval/           evaluations.npz, with success rates, continued across resumes
    RUN/checkpoints/    periodic model and replay buffer checkpoints, each with the run's wall
                        time when it was saved (and one at the end or at an interruption)
    RUN/best_model.zip  best mean evaluation reward, across resumes
    RUN/model.zip       the final (or interrupted) model; RUN/summary.json what the run did

Nothing in it is ever half-written: every file is written to a temporary name and renamed
(:mod:`arm6r_gym.files`), so a kill or a full disk leaves the previous version. ``--force``
removes only a run folder this trainer made (:func:`arm6r_gym.files.remove_run_folder`).
The trainer holds the folder's lock (:func:`arm6r_gym.files.hold_lock`) while it runs.
The checkpoint names and their replay buffers are :mod:`arm6r_gym.agents.callbacks`' own.

A resume (:func:`resolve_call`) takes the command as given: an option it leaves out takes
the run's recorded value, one it gives must equal it (:data:`RESUME_MAY_CHANGE` lists those
a resume may change), and the logs are cut back to the checkpoint's step before they go on
(:func:`truncate_logs`), so what the earlier call logged past it is not kept twice.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import shlex
import sys
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import yaml

from arm6r_gym.files import atomic_path, atomic_write_text, check_run_folder_removable, remove_run_folder
from arm6r_gym.provenance import provenance
from arm6r_gym.yamlfile import load_yaml

if TYPE_CHECKING:
    from arm6r_gym.agents.train import TrainArgs

__all__ = ["ARG_DEFAULTS", "RESUME_MAY_CHANGE", "check_run_dir", "has_checkpoint", "load_checkpoint",
           "prepare_run_dir", "record_call", "recorded_wall_time", "resolve_call", "resume_command",
           "resumed_wall_time", "run_folder", "save_model", "truncate_logs", "write_summary"]

#: The arguments that default to None in :class:`~arm6r_gym.agents.train.TrainArgs` ("not
#: given"): a new run takes these values, a resume the run's recorded ones.
ARG_DEFAULTS = {"env": "Arm6RBallGraspViaPoint-v0", "algo": "sac", "seed": 0, "interpolation": "quintic"}
#: The arguments a resume compares with the run's first call (args.yml); --n-envs and --hp
#: are compared with its config.yml.
_RECORDED = ("env", "algo", "seed", "interpolation", "config")
#: What a resume may change: the run's budget (totals over its calls) and how this call
#: reports and checkpoints. Every other option must be left out or equal the run's value.
RESUME_MAY_CHANGE = ("timesteps", "max_minutes", "checkpoint_freq", "log_every", "progress", "allow_empty_buffer",
                     "device", "threads")
_FLAGS = {"env": "--env", "algo": "--algo", "seed": "--seed", "interpolation": "--interpolation",
          "config": "--config"}


def run_folder(args: TrainArgs) -> Path:
    """``--out``, or ``runs/ALGO_ENV_sSEED`` (the defaults for those not given)."""
    if args.out:
        return Path(args.out)
    algo, env, seed = (ARG_DEFAULTS[k] if getattr(args, k) is None else getattr(args, k)
                       for k in ("algo", "env", "seed"))
    return Path(f"runs/{algo}_{env}_s{seed}")


def has_checkpoint(run: Path) -> bool:
    """A run folder with its config.yml and at least one checkpoint: something to resume."""
    from arm6r_gym.agents.callbacks import list_checkpoints

    return (run / "config.yml").is_file() and bool(list_checkpoints(run / "checkpoints"))


def check_run_dir(args: TrainArgs) -> Path:
    """Refuse, changing nothing, what :func:`prepare_run_dir` would refuse; returns the run
    folder. ``args.resume_or_start`` resumes where there is a checkpoint and else starts,
    replacing a run folder of this trainer's that has none (what a kill before the first
    checkpoint leaves)."""
    run = run_folder(args)
    if args.resume_or_start and has_checkpoint(run):
        return run
    if args.resume:
        if not (run / "config.yml").is_file():
            raise FileNotFoundError(f"--resume: {run} is not a run folder (no config.yml); "
                                    "--resume-or-start starts it when it is not there and resumes it when it is")
        return run
    if run.exists() and not run.is_dir():
        raise FileExistsError(f"{run} exists and is not a folder")
    if run.exists() and any(run.iterdir()):
        if not (args.force or args.resume_or_start):
            raise FileExistsError(f"run folder {run} exists; pass --force to overwrite it or "
                                  "--resume to continue from its last checkpoint")
        check_run_folder_removable(run)
    return run


def prepare_run_dir(args: TrainArgs) -> Path:
    """The run folder, made empty for a new run (removing one this trainer made if
    ``--force``, or if ``--resume-or-start`` found no checkpoint in it) or checked to be a
    run folder for a resume."""
    run = check_run_dir(args)
    if args.resume:
        return run
    if run.exists() and any(run.iterdir()):
        if args.resume_or_start:
            print(f"arm6r train: no checkpoint in {run}: starting the run again", file=sys.stderr)
        remove_run_folder(run)
    run.mkdir(parents=True, exist_ok=True)
    return run


def resolve_call(args: TrainArgs) -> TrainArgs:
    """This call's arguments in full: ``--resume-or-start`` decided (``resume`` set where
    the run folder has a checkpoint); for a new run the defaults (:data:`ARG_DEFAULTS`) for
    what is not given; for a resume the run's recorded values (args.yml) for what is not
    given, and a ValueError naming the option, the run's value and the command's where one
    differs (a resume cannot change it)."""
    run = run_folder(args)
    resume = args.resume or (args.resume_or_start and has_checkpoint(run))
    if not resume:
        return dataclasses.replace(args, resume=False, **{k: v for k, v in ARG_DEFAULTS.items()
                                                            if getattr(args, k) is None})
    path = run / "args.yml"
    recorded = load_yaml(path, "run arguments", allow_aliases=False) if path.is_file() else {}
    if not isinstance(recorded, dict):
        raise ValueError(f"{path}: expected a mapping")
    filled = {}
    for key in _RECORDED:
        have = recorded.get(key, ARG_DEFAULTS.get(key))
        given = getattr(args, key)
        if given is None:
            filled[key] = have
        elif given != have:
            raise ValueError(f"--resume: {_FLAGS[key]}: the run was made with {have!r} ({path}), this command "
                             f"gives {given!r}; a resume cannot change it: leave {_FLAGS[key]} out or give the "
                             "run's value")
    return dataclasses.replace(args, resume=True, **filled)


def resume_command(argv: list[str]) -> str:
    """The command that resumes the run ``argv`` made: itself where it already resumes,
    else itself without --force and with --resume."""
    if "--resume" in argv or "--resume-or-start" in argv:
        return shlex.join(argv)
    return shlex.join([a for a in argv if a != "--force"] + ["--resume"])


def truncate_logs(run: Path, steps: int) -> None:
    """Cut what the run logged past ``steps`` (the checkpoint a resume starts from):
    progress.csv's rows of later steps (and a half-written last line), evaluations.npz's
    later evaluations (the best score found keeps its bar, ``best_mean_reward``); the resume
    logs those steps again. TensorBoard's events are purged by the resume's writer."""
    csv_path = run / "progress.csv"
    if csv_path.is_file():
        text = csv_path.read_text()
        lines = text.splitlines(keepends=True)
        if lines and not lines[-1].endswith("\n"):
            lines = lines[:-1]                              # a row cut by a kill
        if lines:
            header = next(csv.reader([lines[0]]))
            column = header.index("time/total_timesteps") if "time/total_timesteps" in header else None
            keep = len(lines)
            for i, line in enumerate(lines[1:], start=1):
                row = next(csv.reader([line]), [])
                value = row[column] if column is not None and column < len(row) else ""
                try:
                    past = float(value) > steps
                except ValueError:
                    past = False
                if past:
                    keep = i
                    break
            lines = lines[:keep]
        if "".join(lines) != text:
            atomic_write_text(csv_path, "".join(lines))
    npz = run / "eval" / "evaluations.npz"
    if npz.is_file():
        with np.load(npz) as data:
            arrays = dict(data)
        timesteps = np.asarray(arrays.get("timesteps", []))
        kept = timesteps <= steps
        if not kept.all():
            n = len(timesteps)
            best = float(arrays.get("best_mean_reward", -np.inf))
            if "results" in arrays and len(arrays["results"]):
                best = max(best, float(np.max(np.mean(arrays["results"], axis=1))))
            arrays = {k: (v[kept] if v.ndim and len(v) == n else v) for k, v in arrays.items()}
            arrays["best_mean_reward"] = np.array(best)
            with atomic_path(npz, suffix=".npz") as tmp:
                np.savez(tmp, **arrays)


def load_checkpoint(cls, run: Path, env, args: TrainArgs):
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
                    with warnings.catch_warnings():
                        # HER's buffer cuts the episode the checkpoint was saved in, which the resume
                        # does not continue (its envs start new ones): that is right, not a warning
                        warnings.filterwarnings("ignore", message="The last trajectory in the replay buffer")
                        model.load_replay_buffer(buffer)
                except Exception as err:  # noqa: BLE001
                    print(f"arm6r train: warning: replay buffer {buffer.name} is damaged "
                          f"({type(err).__name__}); trying the previous checkpoint", file=sys.stderr)
                    continue
        return model, path
    raise FileNotFoundError(f"--resume: every checkpoint in {run / 'checkpoints'} is damaged")


def record_call(run: Path, args: TrainArgs, hp: dict, argv: list[str]) -> None:
    """A new run writes config.yml, args.yml and command.txt; a resume appends its command
    line to command.txt and its arguments to resumes.yml."""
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


def resumed_wall_time(run: Path, checkpoint: Path) -> float:
    """The run's wall time up to ``checkpoint``, whatever ended the call after it (a kill, a
    sweep's stop): what the checkpoint recorded; for one saved without it, what the finished
    calls recorded in summary.json."""
    from arm6r_gym.agents.callbacks import checkpoint_wall_time

    spent = checkpoint_wall_time(checkpoint)
    return recorded_wall_time(run) if spent is None else spent


def recorded_wall_time(run: Path) -> float:
    """Wall seconds the run's finished calls recorded in summary.json (0 if none)."""
    try:
        return float(json.loads((run / "summary.json").read_text()).get("wall_time_s", 0.0))
    except (OSError, ValueError):
        return 0.0


def save_model(run: Path, model) -> None:
    """The final model, RUN/model.zip."""
    with atomic_path(run / "model.zip", suffix=".zip") as tmp:
        model.save(tmp)


def write_summary(run: Path, args: TrainArgs, timesteps: int, wall_time_s: float, demo: dict,
                  interrupted: str | None = None, clock: dict | None = None) -> None:
    """RUN/summary.json: the run's timesteps, its wall time (``wall_time_s``: the time that
    made the model, its demonstrations and the learning of every call up to the checkpoint
    this call resumed from, plus this call's; what a call spent past its last checkpoint
    before a kill was lost with its steps, and is not counted), the number of resumes (the
    entries of resumes.yml, so a resume after a kill counts too), the demonstrations'
    transitions and time (``demo``, this call's, else those an earlier call recorded), and
    ``interrupted`` (the signal's name) where this call was stopped before the end, the
    ``clock``'s other readings (``eval_time_s``, the part of ``wall_time_s`` the evaluations
    took, and ``robot_time_s``, the training envs' simulated robot seconds), and this call's
    ``provenance`` (commit, package versions, machine); where an earlier call of a resumed
    run ran on another commit, tree state or machine, its provenance is kept in
    ``earlier_provenance`` (oldest first)."""
    previous = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    resumes = load_yaml(run / "resumes.yml", "resume log") if (run / "resumes.yml").exists() else []
    summary = {"env_id": args.env, "algo": args.algo, "timesteps": timesteps,
               "wall_time_s": float(wall_time_s),
               "seed": args.seed, "resumes": len(resumes) if isinstance(resumes, list) else 0,
               **{k: previous[k] for k in ("demo_transitions", "demo_time_s") if k in previous}, **demo,
               **{k: float(v) for k, v in (clock or {}).items()}}
    if interrupted:
        summary["interrupted"] = interrupted
    summary["provenance"] = now = provenance()
    earlier = [p for p in [*previous.get("earlier_provenance", []), previous.get("provenance")]
               if p and _differs(p, now)]
    if earlier:
        summary["earlier_provenance"] = earlier
    atomic_write_text(run / "summary.json", json.dumps(summary, indent=2) + "\n")


def _differs(a: dict, b: dict) -> bool:
    """Two provenance records of calls that ran other code, or on another machine."""
    return any(a.get(k) != b.get(k) for k in ("commit", "dirty", "versions", "machine"))
