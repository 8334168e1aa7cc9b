"""The trainer's run folder: made (or reused by a resume), recorded, read back.

Layout::

    RUN/config.yml      the resolved hyperparameters (after --hp overrides); a resume reads it
    RUN/args.yml        the arguments of the first call (RUN/resumes.yml: those of each resume)
    RUN/command.txt     the exact command lines, one per call
    RUN/progress.csv    SB3's CSV log, appended across resumes (TensorBoard events in RUN/tb/)
    RUN/eval/           evaluations.npz, with success rates, appended across resumes
    RUN/checkpoints/    periodic model and replay buffer checkpoints
    RUN/best_model.zip  best mean evaluation reward, across resumes
    RUN/model.zip       the final model; RUN/summary.json what the run did

Nothing in it is ever half-written: every file is written to a temporary name and renamed
(:mod:`arm6r_gym.files`), so a kill or a full disk leaves the previous version. ``--force``
removes only a run folder this trainer made (:func:`arm6r_gym.files.remove_run_folder`).
The checkpoint names and their replay buffers are :mod:`arm6r_gym.agents.callbacks`' own.
"""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from arm6r_gym.files import atomic_path, atomic_write_text, remove_run_folder
from arm6r_gym.yamlfile import load_yaml

if TYPE_CHECKING:
    from arm6r_gym.agents.train import TrainArgs

__all__ = ["load_checkpoint", "prepare_run_dir", "record_call", "recorded_wall_time", "run_folder",
           "save_model", "write_summary"]


def run_folder(args: TrainArgs) -> Path:
    """``--out``, or ``runs/ALGO_ENV_sSEED``."""
    return Path(args.out or f"runs/{args.algo}_{args.env}_s{args.seed}")


def prepare_run_dir(args: TrainArgs) -> Path:
    """The run folder, made empty for a new run (removing one this trainer made if
    ``--force``) or checked to be a run folder for a resume."""
    run = run_folder(args)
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


def write_summary(run: Path, args: TrainArgs, timesteps: int, learn_seconds: float, demo: dict) -> None:
    """RUN/summary.json: the run's timesteps, its wall time summed over every finished call
    (this call's learning plus its demonstrations: they are part of what the run cost), the
    number of resumes, and the demonstrations' transitions and time (``demo``, this call's,
    else those an earlier call recorded)."""
    previous = json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    summary = {"env_id": args.env, "algo": args.algo, "timesteps": timesteps,
               "wall_time_s": (previous.get("wall_time_s", 0.0) + learn_seconds
                               + demo.get("demo_time_s", 0.0)),
               "seed": args.seed, "resumes": previous.get("resumes", -1) + 1,
               **{k: previous[k] for k in ("demo_transitions", "demo_time_s") if k in previous}, **demo}
    atomic_write_text(run / "summary.json", json.dumps(summary, indent=2) + "\n")
