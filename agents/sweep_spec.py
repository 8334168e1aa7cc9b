"""A sweep's spec (the YAML of ``arm6r sweep``: envs × algos × seeds, with timesteps,
max_minutes, hp, env_kwargs), its trials, the checks made before Ray starts, and the state
of a trial's run folder."""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass
from pathlib import Path

from arm6r_gym.agents.hyperparams import ALGOS
from arm6r_gym.envs.make import check_env_id
from arm6r_gym.yamlfile import load_yaml, short

__all__ = ["SweepSpec", "Trial", "check_configurations", "load_spec", "spec_difference", "train_command", "trial_args",
           "trial_state"]

_SPEC_KEYS = {"envs", "algos", "seeds", "timesteps", "max_minutes", "hp", "env_kwargs", "checkpoint_freq",
              "seeds_per_env"}


@dataclass(frozen=True)
class Trial:
    env: str
    algo: str
    seed: int

    @property
    def name(self) -> str:
        return f"{self.algo}_{self.env}_s{self.seed}"

    @property
    def config(self) -> str:
        return f"{self.algo}_{self.env}"


@dataclass
class SweepSpec:
    envs: list
    algos: list
    seeds: list
    timesteps: int
    max_minutes: float | None = None
    hp: dict | None = None
    env_kwargs: dict | None = None
    checkpoint_freq: int = 10_000
    seeds_per_env: dict | None = None

    def seeds_of(self, env: str) -> list[int]:
        return list((self.seeds_per_env or {}).get(env, self.seeds))

    def trials(self) -> list[Trial]:
        """Seed-major: every configuration's first seed runs before any second seed, so a
        sweep stopped part-way has covered every configuration."""
        seeds = sorted({s for e in self.envs for s in self.seeds_of(e)})
        return [Trial(e, a, int(s)) for s, e, a in itertools.product(seeds, self.envs, self.algos)
                if s in self.seeds_of(e)]


def load_spec(path: str | Path) -> SweepSpec:
    """Read and check a sweep spec; errors name the file and the key."""
    data = load_yaml(path, "sweep spec")
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping with envs, algos, seeds, timesteps")
    for key in data:
        if key not in _SPEC_KEYS:
            raise ValueError(f"{path}: key {short(key)}: unknown (known: {', '.join(sorted(_SPEC_KEYS))})")
    for key in ("envs", "algos", "seeds", "timesteps"):
        if key not in data:
            raise ValueError(f"{path}: key '{key}': missing")
    for key in ("envs", "algos", "seeds"):
        if not isinstance(data[key], list) or not data[key]:
            raise ValueError(f"{path}: key '{key}': expected a non-empty list, got {short(data[key])}")
    _check_envs_and_algos(path, data)
    if not all(isinstance(s, int) and not isinstance(s, bool) for s in data["seeds"]):
        raise ValueError(f"{path}: key 'seeds': expected integers, got {short(data['seeds'])}")
    _check_seeds_per_env(path, data)
    if not isinstance(data["timesteps"], int) or data["timesteps"] < 1:
        raise ValueError(f"{path}: key 'timesteps': expected a positive integer, got {short(data['timesteps'])}")
    for key in ("hp", "env_kwargs"):
        if data.get(key) is not None and not isinstance(data[key], dict):
            raise ValueError(f"{path}: key '{key}': expected a mapping, got {short(data[key])}")
    return SweepSpec(**data)


def _check_envs_and_algos(path, data: dict) -> None:
    for env in data["envs"]:
        try:
            check_env_id(env)
        except ValueError as err:
            raise ValueError(f"{path}: key 'envs': {err}") from None
    for algo in data["algos"]:
        if algo not in ALGOS:
            raise ValueError(f"{path}: key 'algos': unknown algorithm {short(algo)} (known: {', '.join(ALGOS)})")


def _check_seeds_per_env(path, data: dict) -> None:
    per_env = data.get("seeds_per_env")
    if per_env is None:
        return
    if not isinstance(per_env, dict):
        raise ValueError(f"{path}: key 'seeds_per_env': expected a mapping of env ids to seeds")
    for env, seeds in per_env.items():
        if env not in data["envs"]:
            raise ValueError(f"{path}: key 'seeds_per_env': {short(env)} is not one of the spec's envs")
        if (not isinstance(seeds, list) or not seeds
                or not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds)):
            raise ValueError(f"{path}: key 'seeds_per_env': {env}: expected a list of integers")


def check_configurations(spec: SweepSpec, path: str | Path) -> None:
    """Resolve every configuration's hyperparameters as a new trial of it will (the
    algorithm's YAML entry, the spec's ``hp`` and ``env_kwargs`` on top, the trainer's
    checks) and make its environment with its ``env_kwargs``, before Ray starts; a mistake
    raises ValueError naming the spec file, the key and the configuration."""
    from arm6r_gym.agents.hyperparams import algo_class, check_hyperparams, resolve_hyperparams
    from arm6r_gym.envs.make import make_env

    for env_id, algo in itertools.product(spec.envs, spec.algos):
        config = f"configuration {algo}_{env_id}"
        cls = algo_class(algo)
        check_hyperparams(cls, spec.hp or {}, f"{path}: key 'hp'", config)
        args = trial_args(Trial(env_id, algo, 0), spec, Path("."), resume=False)
        try:
            hp = resolve_hyperparams(args, cls, Path(args.out))
        except ValueError as err:
            raise ValueError(f"{path}: {config}: {err}") from None
        eval_freq = hp.get("eval_freq", 5000)
        if isinstance(eval_freq, int) and eval_freq > spec.timesteps:
            raise ValueError(f"{path}: {config}: eval_freq {eval_freq} is above timesteps {spec.timesteps}: its "
                             "trials would finish without an evaluation, so the study would have no success "
                             "figure; give hp.eval_freq at most timesteps")
        env_kwargs = {"interpolation": args.interpolation, **hp.get("env_kwargs", {})}
        try:
            make_env(env_id, **env_kwargs).close()
        except (TypeError, ValueError, KeyError) as err:
            message = " ".join(str(err).split()) or type(err).__name__
            raise ValueError(f"{path}: key 'env_kwargs': {config}: {message}") from None


def spec_difference(old: SweepSpec, new: SweepSpec) -> tuple[str, object, object] | None:
    """The first key (``hp.learning_rate`` for a nested one) where two specs differ, with
    its old and new values (``None`` where a key is absent); None when they are the same."""
    def normal(spec):
        d = dict(vars(spec))
        for key in ("hp", "env_kwargs", "seeds_per_env"):
            d[key] = d[key] or {}
        return d

    def first(a, b, prefix):
        if isinstance(a, dict) and isinstance(b, dict):
            for key in [*a, *(k for k in b if k not in a)]:
                found = first(a.get(key), b.get(key), f"{prefix}{key}.")
                if found:
                    return found
            return None
        return None if a == b else (prefix[:-1], a, b)

    return first(normal(old), normal(new), "")


def trial_args(trial: Trial, spec: SweepSpec, out: Path, resume: bool):
    from arm6r_gym.agents.train import TrainArgs

    hp = [f"{k}={json.dumps(v)}" for k, v in (spec.hp or {}).items()]          # JSON is YAML
    if spec.env_kwargs:
        hp.append(f"env_kwargs={json.dumps(spec.env_kwargs)}")
    return TrainArgs(env=trial.env, algo=trial.algo, out=str(out / "runs" / trial.name), timesteps=spec.timesteps,
                     seed=trial.seed, hp=[] if resume else hp, max_minutes=spec.max_minutes, resume=resume,
                     progress=False, log_every=0, checkpoint_freq=spec.checkpoint_freq,
                     interpolation=(spec.env_kwargs or {}).get("interpolation", "quintic"))


def train_command(args) -> list[str]:
    """The ``arm6r train`` command line that runs ``args`` (a trial's
    :func:`trial_args`): what a trial records in its run's command.txt, so the line can be run
    again by hand (until this, a trial recorded ``arm6r sweep TRIAL``, which is no command)."""
    cmd = ["arm6r", "train", "--env", args.env, "--algo", args.algo, "--out", args.out,
           "--timesteps", str(args.timesteps), "--seed", str(args.seed), "--interpolation", args.interpolation,
           "--checkpoint-freq", str(args.checkpoint_freq), "--log-every", str(args.log_every)]
    if args.max_minutes is not None:
        cmd += ["--max-minutes", str(args.max_minutes)]
    if not args.progress:
        cmd.append("--no-progress")
    if args.resume:
        cmd.append("--resume")
    if args.hp:
        cmd += ["--hp", *args.hp]
    return cmd


def trial_state(run: Path, timesteps: int, max_minutes: float | None = None) -> str:
    """"done" (reached timesteps, or used its whole wall-clock budget), "partial" (has
    checkpoints) or "new"."""
    summary = run / "summary.json"
    if summary.exists():
        try:
            s = json.loads(summary.read_text())
        except json.JSONDecodeError:
            s = {}
        if s.get("timesteps", 0) >= timesteps:
            return "done"
        if max_minutes and s.get("wall_time_s", 0.0) >= 0.99 * 60.0 * max_minutes:
            return "done"
    if (run / "config.yml").exists() and any((run / "checkpoints").glob("model_*_steps.zip")):
        return "partial"
    return "new"


