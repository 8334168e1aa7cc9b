"""Hyperparameters of the trainer: one YAML per algorithm, ``configs/train/<algo>.yml``, keyed
by env id; ``--hp key=value`` overrides; the checks that run before a run folder is touched.

An entry's keys are either keywords of the algorithm's constructor (``learning_rate``,
``buffer_size``, ...) or keys the trainer reads itself (:data:`TRAINER_KEYS`: step budget,
vectorisation, HER, env kwargs, evaluation, planner demonstrations).
"""

from __future__ import annotations

import copy
import difflib
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import yaml

from arm6r_gym.checks import choice, integer, number
from arm6r_gym.yamlfile import load_yaml, short

if TYPE_CHECKING:
    from arm6r_gym.agents.train import TrainArgs

__all__ = ["ALGOS", "BUDGET_KEYS", "JAX_ALGOS", "OFF_POLICY_ALGOS", "TORCH_ALGOS", "TRAINER_KEYS", "algo_class",
           "algo_kwargs", "check_hyperparams", "check_max_minutes", "load_hyperparams", "one_xla_thread",
           "parse_overrides", "resolve_hyperparams"]

#: Stable-Baselines3's algorithms (and sb3-contrib's TQC), on torch
TORCH_ALGOS = ("ppo", "sac", "td3", "tqc")
#: SBX's algorithms (Stable-Baselines3's interface, JAX underneath, each update one compiled
#: function), behind the ``jax`` extra: the name here, the class in :mod:`sbx`
JAX_ALGOS = {"sbx_sac": "SAC", "sbx_tqc": "TQC", "sbx_crossq": "CrossQ"}
ALGOS = TORCH_ALGOS + tuple(JAX_ALGOS)
#: The algorithms with a replay buffer (what demonstrations fill): all but PPO
OFF_POLICY_ALGOS = tuple(a for a in ALGOS if a != "ppo")
_OFF_POLICY_TEXT = ", ".join(OFF_POLICY_ALGOS[:-1]) + f" or {OFF_POLICY_ALGOS[-1]}"
#: The SBX algorithms take SAC's entries (``configs/train/sac.yml``: the same keywords), less the
#: keys an algorithm has no use for (CrossQ has no target network, so no ``tau``).
SAC_ENTRIES_WITHOUT = {"sbx_sac": (), "sbx_tqc": (), "sbx_crossq": ("tau",)}
#: Keys of a hyperparameter entry that the trainer reads; the others go to the algorithm.
TRAINER_KEYS = {"n_timesteps", "n_envs", "vec_env", "her", "env_kwargs", "eval_freq",
                "eval_episodes", "max_minutes", "env_id", "algo", "demos", "demos_dataset"}
#: The run's budget, totals over its calls: the keys a resume may change (--timesteps,
#: --max-minutes or --hp); every other --hp key a resume gives must equal the run's value.
BUDGET_KEYS = ("n_timesteps", "max_minutes")


def check_max_minutes(name: str, value) -> float | None:
    """A wall-time budget: a positive finite number of minutes, or None (no limit)."""
    if value is None:
        return None
    try:
        return number(name, value, 0, low_open=True)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive finite number of minutes (leave it out for no limit), "
                         f"got {value!r}") from None


def one_xla_thread() -> None:
    """One thread for XLA's CPU backend (JAX, SBX), as ``torch.set_num_threads(1)`` gives the
    torch algorithms a core each. XLA reads its flags when JAX starts: a process that has
    already imported JAX keeps what it had."""
    import os
    import sys

    flags = os.environ.get("XLA_FLAGS", "")
    if "jax" not in sys.modules and "xla_cpu_multi_thread_eigen" not in flags:
        os.environ["XLA_FLAGS"] = f"{flags} --xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1".strip()


def algo_class(algo: str):
    """The Stable-Baselines3 (sb3-contrib for tqc, SBX for the ``sbx_`` names) class of ``algo``."""
    import stable_baselines3 as sb3

    if algo in JAX_ALGOS:
        try:
            import sbx
        except ImportError:
            raise ImportError(f"{algo} needs the optional extra: pip install 'arm6r-gym[jax]'") from None
        return getattr(sbx, JAX_ALGOS[algo])
    if algo == "tqc":
        try:
            from sb3_contrib import TQC
        except ImportError:
            raise ImportError("TQC needs the optional extra: pip install 'arm6r-gym[contrib]'") from None
        return TQC
    choice("algorithm", algo, ALGOS)
    return {"ppo": sb3.PPO, "sac": sb3.SAC, "td3": sb3.TD3}[algo]


def load_hyperparams(algo: str, env_id: str, path: str | Path | None = None) -> dict:
    """The YAML entry for ``env_id`` in ``configs/train/<algo>.yml`` (or ``path``); an SBX
    algorithm's is SAC's, less the keys it does not take, with the changes its own file
    (``configs/train/sbx_sac.yml``: the learner issue's winners) gives for the id, if any."""
    if path is None and algo in SAC_ENTRIES_WITHOUT:
        entry = load_hyperparams("sac", env_id)
        own = Path(str(resources.files("arm6r_gym.configs") / "train" / f"{algo}.yml"))
        if own.is_file():
            data = load_yaml(own, "hyperparameter file", allow_aliases=True)
            changes = data.get(env_id) if isinstance(data, dict) else None
            if changes is not None and not isinstance(changes, dict):
                raise ValueError(f"{own}: entry {env_id!r}: expected a mapping, got {short(changes)}")
            entry.update(changes or {})
        return {k: v for k, v in entry.items() if k not in SAC_ENTRIES_WITHOUT[algo]}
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
    known |= TRAINER_KEYS | {"policy", "action_noise"}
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


def resolve_hyperparams(args: TrainArgs, cls, run: Path) -> dict:
    """The run's hyperparameters, checked, before anything is written: from the YAML (plus
    ``--hp``) for a new run, from the run folder ``run``'s own config.yml for a resume."""
    if args.resume:
        source = str(run / "config.yml")
        hp = load_yaml(source, "run config", allow_aliases=False)
        if not isinstance(hp, dict):
            raise ValueError(f"{source}: expected a mapping")
        for key, want in (("env_id", args.env), ("algo", args.algo)):
            if hp.get(key) != want:
                raise ValueError(f"{source}: the run was made with {key} {hp.get(key)!r}, not {want!r}")
        hp = {k: v for k, v in hp.items() if k not in ("env_id", "algo")}
        # an unchanged command resumes: what it gives must be what the run has (its budget aside)
        overrides = parse_overrides(args.hp)
        check_hyperparams(cls, overrides, "--hp", args.env)
        for key, value in overrides.items():
            if key in BUDGET_KEYS:
                hp[key] = value
            elif hp.get(key) != value:
                raise ValueError(f"--resume: --hp {key}: the run has {hp.get(key)!r} ({source}), this command gives "
                                 f"{value!r}; a resume cannot change it: leave it out or give the run's value")
        if args.n_envs is not None and args.n_envs != int(hp.get("n_envs", 1)):
            raise ValueError(f"--resume: --n-envs: the run has {int(hp.get('n_envs', 1))} ({source}), this command "
                             f"gives {args.n_envs}; a resume cannot change it: leave it out or give the run's value")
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
        hp["max_minutes"] = check_max_minutes("--max-minutes", args.max_minutes)
    def where(key: str) -> str:                       # the value's own source: --hp, or the file
        return f"--hp {key}" if key in overrides else f"{source}: {key}"

    integer(where("n_timesteps"), hp.get("n_timesteps"), 1)
    check_max_minutes(where("max_minutes"), hp.get("max_minutes"))
    if not isinstance(hp.get("env_kwargs", {}), dict):
        raise ValueError(f"{where('env_kwargs')} must be a mapping, got {short(hp.get('env_kwargs'))}")
    demos = integer(where("demos"), hp.get("demos", 0), 0, 10_000)
    if demos and args.algo not in OFF_POLICY_ALGOS:
        raise ValueError(f"{where('demos')} {demos}: demos fill a replay buffer: they need {_OFF_POLICY_TEXT}, "
                         f"not {args.algo}")
    _check_demos_dataset(hp.get("demos_dataset"), args.algo, "--hp" if "demos_dataset" in overrides else source)
    return hp


def _check_demos_dataset(dataset, algo: str, source: str) -> None:
    """``demos_dataset``: None, or a Minari dataset folder or id for an off-policy algorithm."""
    if dataset is None:
        return
    if not isinstance(dataset, str) or not dataset.strip():
        raise ValueError(f"{source}: demos_dataset must be a Minari dataset folder or id (a string), "
                         f"got {short(dataset)}")
    if algo not in OFF_POLICY_ALGOS:
        raise ValueError(f"{source}: demos_dataset fills a replay buffer: it needs {_OFF_POLICY_TEXT}, not {algo}")


def algo_kwargs(hp: dict, env, algo: str) -> dict:
    """The algorithm's constructor keywords from ``hp``: the trainer's own keys dropped,
    ``action_noise: {sigma: s}`` as Gaussian noise, ``her`` as SB3's HER replay buffer."""
    from stable_baselines3 import HerReplayBuffer
    from stable_baselines3.common.noise import NormalActionNoise

    # a copy: SB3 writes into the dicts it is given (policy_kwargs gains use_sde), and the
    # run's config.yml, which a resume compares with its command, must hold what was asked
    kwargs = copy.deepcopy({k: v for k, v in hp.items() if k not in TRAINER_KEYS})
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
