"""Offline datasets in `Minari <https://minari.farama.org>`_'s format (``arm6r dataset``):
whole episodes of the planner, the planner with action noise, uniform random actions or a
saved model, recorded with Minari's ``DataCollector``, with the env's spec (so
``dataset.recover_environment()`` rebuilds the env), an evaluation env and reference scores.

Variants, after D4RL: ``expert`` (the planner), ``medium`` (the planner, each action
perturbed by Gaussian noise of std ``noise`` on the action normalised to [-1, 1], then
clipped to the box), ``random`` (uniform actions in the box) and, for a model ``.zip``,
``model-<file stem>``. A dataset's id is ``arm6r/<task>-<mode>-<reward>/<variant>-v0``
(:func:`dataset_id`), e.g. ``arm6r/grasp-viapoint-sparse/expert-v0``, and it lives where
Minari looks for that id: ``ROOT/<id>/`` under the datasets root ``ROOT`` (``--out``, else
``MINARI_DATASETS_PATH``, else ``~/.minari/datasets``, Minari 0.5's own rule).

Reproducible: episode ``k`` resets with seed ``seed + k`` (Minari stores it with the
episode), and the noise or random actions of episode ``k`` come from
``numpy.random.default_rng(seed + k)``. Every stored action is in the action space, as
float32: the action the env executed.

Infos. Minari stores infos only if every info of an episode has the same keys, and this
env's reset info (``is_success``, ``sim_time``) is not its step info. The recorder changes
nothing the env returns; what it stores (:class:`InfoView`, a Minari step-data callback)
is, for every info of an episode, the numeric (bool, int, float) keys of the env's step
info: the reset's own keys keep their values, a key a reset (or a step) lacks gets a neutral
value, ``False``, the index's own "none" for an index (``ik_branch`` -1, ``wall_first_link``
-2), ``0`` for another integer, ``NaN`` for a float ("not measured"). Text keys
(``ik_reason``, ``ik_branch_name``) are not stored; ``ik_branch_name`` is
``arm6r_gym.kinematics.BRANCH_NAMES[ik_branch]``. The key set is read from one step of a
separate env of the same id before the recording starts.

Writes are whole or nothing: the recording goes to a hidden temporary folder beside the
target, ``.<name>.<random>.tmp``, which is renamed into place at the end, so a SIGKILL
leaves no dataset (the next recording of the same id removes the hidden leftover); SIGINT
and SIGTERM remove it at once. ``--force`` replaces only a dataset this command made (the
marker file :data:`MARKER` and nothing but ``data/`` beside it).

Minari is imported only here and only when a dataset is used: ``pip install
'arm6r-gym[minari]'`` (Minari with its HDF5 storage and JAX, which its ``DataCollector``
needs; Minari 0.5 needs Python 3.11).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from arm6r_gym.checks import integer, number

__all__ = ["FLAT_KEYS", "MARKER", "NEUTRAL_INDEX", "REFERENCE_SEED", "InfoView", "dataset_id", "datasets_root",
           "default_variant", "flat_observation", "import_minari", "info_schema", "offline_arrays", "open_dataset",
           "record_dataset"]

#: The file ``arm6r dataset`` writes into every dataset folder it makes (what it ran with);
#: ``--force`` removes nothing without it.
MARKER = "arm6r_dataset.json"
#: The file in a temporary recording folder that says this command made it.
STAGING_MARKER = ".arm6r-dataset-staging"
#: Reference scores are measured on episodes reset with seeds REFERENCE_SEED + i, the same for
#: every dataset of an env (so its variants share them) and far from the recording seeds.
REFERENCE_SEED = 1_000_000
#: Integer info keys that are indices, with the value that means "none" (the env's own).
NEUTRAL_INDEX = {"ik_branch": -1, "wall_first_link": -2}
_NAME_RE = re.compile(r"[a-z0-9][-_a-z0-9]*")


def import_minari(recording: bool = False):
    """The ``minari`` module, or ImportError naming the extra that installs it (and JAX,
    which Minari's ``DataCollector`` needs, where ``recording``)."""
    try:
        import minari
    except ImportError:
        raise ImportError("Minari datasets need the optional extra: pip install 'arm6r-gym[minari]' "
                          "(Minari 0.5 with HDF5 and JAX; Python 3.11 or later)") from None
    if recording:
        try:
            import jax  # noqa: F401
        except ImportError:
            raise ImportError("recording a Minari dataset needs JAX (Minari's DataCollector uses it): "
                              "pip install 'arm6r-gym[minari]'") from None
    return minari


def datasets_root(out: str | os.PathLike | None = None) -> Path:
    """The datasets root: ``out``, else ``$MINARI_DATASETS_PATH``, else ``~/.minari/datasets``
    (the rule of Minari 0.5's ``get_dataset_path``)."""
    if out is not None and str(out) != "":
        return Path(out)
    env = os.environ.get("MINARI_DATASETS_PATH")
    return Path(env) if env else Path.home() / ".minari" / "datasets"


def default_variant(policy: str, noise: float = 0.0) -> str:
    """``expert`` (planner), ``medium`` (planner with noise), ``random``, or
    ``model-<stem>`` for a model zip (``-noise`` appended with noise)."""
    if policy == "planner":
        return "medium" if noise > 0 else "expert"
    if policy == "random":
        return "random"
    stem = re.sub(r"[^-_a-z0-9]+", "-", Path(policy).stem.lower()).strip("-_") or "model"
    return f"model-{stem}" + ("-noise" if noise > 0 else "")


def dataset_id(env_id: str, variant: str, version: int = 0) -> str:
    """``arm6r/<task>-<mode>-<reward>/<variant>-v<version>`` of a registered env id.

    >>> dataset_id("Arm6RBallOverWallEEDeltaDense-v0", "medium")
    'arm6r/overwall-eedelta-dense/medium-v0'
    """
    from arm6r_gym.envs.make import check_env_id
    from arm6r_gym.envs.registry import spec_of

    spec = spec_of(check_env_id(env_id))
    if not isinstance(variant, str) or not _NAME_RE.fullmatch(variant) or re.search(r"-v\d+$", variant):
        raise ValueError(f"--name must be lowercase letters, digits, '-' and '_' (starting with a letter or digit, "
                         f"not ending in -vN), got {variant!r}")
    return f"arm6r/{spec.task.lower()}-{spec.mode.lower()}-{spec.reward}/{variant}-v{version}"


# ------------------------------------------------------------------------------ infos

class InfoView:
    """Minari step-data callback (``DataCollector(step_data_callback=...)`` calls it with no
    arguments, so bind ``schema`` with :func:`functools.partial`): the step data as the env
    gave it, but the info reduced to ``schema``'s keys, each cast to the schema's type, a
    missing one given the schema's neutral value (see the module docstring)."""

    def __init__(self, schema: dict):
        self.schema = dict(schema)

    def view(self, info: dict) -> dict:
        out = {}
        for key, neutral in self.schema.items():
            value = info.get(key, neutral)
            out[key] = type(neutral)(value)
        return out

    def __call__(self, env, obs, info, action=None, rew=None, terminated=None, truncated=None) -> dict:
        return {"action": action, "observation": obs, "reward": rew, "terminated": terminated,
                "truncated": truncated, "info": self.view(info)}


def info_schema(info: dict) -> dict:
    """The stored info keys of a step info, each with its neutral value (the type's)."""
    schema = {}
    for key in sorted(info):
        value = info[key]
        if isinstance(value, (bool, np.bool_)):
            schema[key] = False
        elif isinstance(value, (int, np.integer)):
            schema[key] = NEUTRAL_INDEX.get(key, 0)
        elif isinstance(value, (float, np.floating)):
            schema[key] = math.nan
    return schema


def _probe_schema(env) -> dict:
    """The info schema of ``env``'s id from one step (the action space's centre)."""
    env.reset(seed=REFERENCE_SEED)
    low, high = env.action_space.low, env.action_space.high
    *_, info = env.step(((low + high) / 2).astype(env.action_space.dtype))
    return info_schema(info)


# ------------------------------------------------------------------------------ policies

class _Actor:
    """The recorded policy: the planner, a model or uniform random actions, with optional
    Gaussian noise on the normalised action; every action clipped to the box, as float32."""

    def __init__(self, policy: str, env, env_id: str, noise: float, model=None):
        self.space = env.action_space
        self.low = self.space.low.astype(np.float64)
        self.high = self.space.high.astype(np.float64)
        self.noise = float(noise)
        self.random = policy == "random"
        if model is not None:
            self.policy = model                   # a model zip, loaded and checked before the recording
        elif not self.random:
            from arm6r_gym.agents.evaluate import load_policy

            self.policy = load_policy(policy, env, env_id=env_id)
        self.rng = np.random.default_rng(0)

    def start(self, episode_seed: int) -> None:
        self.rng = np.random.default_rng(episode_seed)

    def __call__(self, obs) -> np.ndarray:
        if self.random:
            a = self.rng.uniform(self.low, self.high)
        else:
            a, _ = self.policy.predict(obs, deterministic=True)
            a = np.asarray(a, dtype=np.float64).reshape(self.space.shape)
            if self.noise > 0:
                u = 2.0 * (a - self.low) / (self.high - self.low) - 1.0
                u = np.clip(u + self.rng.normal(0.0, self.noise, u.shape), -1.0, 1.0)
                a = self.low + (u + 1.0) / 2.0 * (self.high - self.low)
        return np.clip(a, self.low, self.high).astype(self.space.dtype)


def _episode(env, actor: _Actor, seed: int) -> tuple[float, int, dict]:
    """One whole episode of ``actor`` from ``reset(seed=seed)``: its return, steps and last info."""
    obs, info = env.reset(seed=seed)
    actor.start(seed)
    total, steps, done = 0.0, 0, False
    while not done:
        obs, reward, term, trunc, info = env.step(actor(obs))
        total += float(reward)
        steps += 1
        done = term or trunc
    return total, steps, info


def _reference_score(env, actor: _Actor, episodes: int, stop=None) -> float:
    returns = []
    for i in range(episodes):
        if stop is not None:
            stop.check()
        returns.append(_episode(env, actor, REFERENCE_SEED + i)[0])
    return float(np.mean(returns))


# ------------------------------------------------------------------------------ folders

def _check_target(target: Path, force: bool) -> None:
    """Before any work: ``target`` must not exist, or (``force``) be a dataset made here."""
    if not (target.exists() or target.is_symlink()):
        return
    if not force:
        raise FileExistsError(f"{target} exists; pass --force to replace it (only a dataset arm6r dataset made)")
    why = None
    if target.is_symlink():
        why = "it is a symbolic link"
    elif not target.is_dir():
        why = "it is not a folder"
    elif not (target / MARKER).is_file():
        why = f"it is not a dataset made by arm6r dataset (no {MARKER})"
    else:
        foreign = sorted(e.name for e in target.iterdir() if e.name not in (MARKER, "data"))
        if foreign:
            why = f"it holds files arm6r dataset does not write ({', '.join(foreign[:3])})"
    if why:
        raise ValueError(f"--force will not remove {target}: {why}")


def _remove_stale_staging(target: Path) -> None:
    """Remove the temporary folders of earlier recordings of ``target`` that were killed
    (called with ``target``'s lock held: no live recording owns them)."""
    for tmp in target.parent.glob(f".{target.name}.*.tmp"):
        if tmp.is_dir() and not tmp.is_symlink() and (tmp / STAGING_MARKER).is_file():
            print(f"arm6r dataset: removing {tmp}, left by a recording that was killed", file=sys.stderr)
            shutil.rmtree(tmp, ignore_errors=True)


@contextlib.contextmanager
def _minari_root(path: Path):
    """``MINARI_DATASETS_PATH`` set to ``path`` for the block (Minari reads it at each call)."""
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(path)
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def _publish(staging: Path, ds_id: str, root: Path, target: Path) -> None:
    """Rename the finished dataset into place (an old one made here is moved aside first,
    into ``staging``, which the caller removes) and give the root Minari's namespace files."""
    built = staging / ds_id
    if target.exists() or target.is_symlink():
        os.replace(target, staging / "replaced")
    os.replace(built, target)
    # Minari's namespace metadata (namespace_metadata.json in each namespace folder), where missing
    parts = Path(ds_id).parts[:-1]
    for i in range(1, len(parts) + 1):
        ns = Path(*parts[:i])
        src, dst = staging / ns / "namespace_metadata.json", root / ns / "namespace_metadata.json"
        if src.is_file() and not dst.exists():
            shutil.copyfile(src, dst)


# ------------------------------------------------------------------------------ recording

def record_dataset(env_id: str, policy: str = "planner", episodes: int = 100, out: str | None = None,
                   noise: float = 0.0, seed: int = 0, force: bool = False, name: str | None = None,
                   ref_episodes: int = 100, progress: bool = True, command: str | None = None,
                   env_kwargs: dict | None = None, allow_env_mismatch: bool = False) -> dict:
    """Record ``episodes`` episodes of ``policy`` (``"planner"``, ``"random"`` or a model zip)
    on ``env_id`` (made with ``env_kwargs``, which the dataset's env spec keeps, so
    ``recover_environment()`` makes the same env) into the Minari dataset :func:`dataset_id` (``name`` or
    :func:`default_variant`) under :func:`datasets_root` ``(out)``; returns a summary
    (``dataset_id``, ``path``, ``episodes``, ``steps``, ``success_rate``, ``mean_return``,
    ``ref_min_score``, ``ref_max_score``, ...). The reference scores are the mean returns of
    random actions and of the planner on ``ref_episodes`` episodes (seeds
    :data:`REFERENCE_SEED` + i). A model zip trained on another env id, arm or space options
    is refused before any episode runs, unless ``allow_env_mismatch``
    (:func:`~arm6r_gym.agents.evaluate.load_policy`). SIGINT/SIGTERM stop it, from its first
    moment to the dataset's rename into place, write nothing and raise
    :class:`~arm6r_gym.agents.evaluate.Interrupted`."""
    from arm6r_gym.agents.evaluate import SEED_MAX, Interrupted, SignalStop, check_seed
    from arm6r_gym.envs.make import check_env_id
    from arm6r_gym.files import hold_lock

    check_env_id(env_id)
    episodes = integer("--episodes", episodes, 1)
    seed = check_seed(seed)
    if seed + episodes - 1 > SEED_MAX:
        raise ValueError(f"--seed {seed} + --episodes {episodes} - 1 exceeds the largest seed {SEED_MAX}")
    noise = number("--noise", noise, low=0)
    if policy == "random" and noise > 0:
        raise ValueError("--noise perturbs the planner's or a model's actions; --policy random takes none")
    if policy not in ("planner", "random") and not Path(policy).is_file():
        raise FileNotFoundError(f"--policy: model file not found: {policy} (or give planner or random)")
    ref_episodes = integer("--ref-episodes", ref_episodes, 1)
    ds_id = dataset_id(env_id, name if name is not None else default_variant(policy, noise))
    root = datasets_root(out).expanduser().absolute()    # Minari's storage needs an absolute path
    if root.exists() and not root.is_dir():
        raise NotADirectoryError(f"--out {root}: is a file, not a folder")
    target = root / ds_id
    _check_target(target, force)
    # a signal from here to the rename (JAX importing included) writes nothing; one that
    # arrived earlier, or that a library swallowed, stops it all the same
    summary = None
    with SignalStop(mode="raise") as stop:
        try:
            stop.check()
            minari = import_minari(recording=True)
            stop.check()
            target.parent.mkdir(parents=True, exist_ok=True)
            with hold_lock(target, "dataset"):
                _check_target(target, force)         # again: another writer may have just finished
                _remove_stale_staging(target)
                staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent))
                try:
                    (staging / STAGING_MARKER).write_text(f"{os.getpid()}\n")
                    summary = _record_into(minari, staging, env_id, dict(env_kwargs or {}), policy, episodes, noise,
                                           seed, ds_id, ref_episodes, progress, allow_env_mismatch)
                    marker = {"made_by": "arm6r dataset", "dataset_id": ds_id, "env_id": env_id,
                              "env_kwargs": dict(env_kwargs or {}), "policy": policy,
                              "noise": noise, "seed": seed, "episodes": episodes, "ref_episodes": ref_episodes,
                              "reference_seed": REFERENCE_SEED, "arm6r_gym_version": _version(),
                              "command": command or " ".join(sys.argv)}
                    (staging / ds_id / MARKER).write_text(json.dumps(marker, indent=2, default=str) + "\n")
                    stop.mode = "hold"                   # the rename is not cut in two
                    if stop.signum:                      # a signal the recording's libraries swallowed
                        raise KeyboardInterrupt
                    _publish(staging, ds_id, root, target)
                finally:
                    shutil.rmtree(staging, ignore_errors=True)
            if stop.signum:                              # it came during the rename: the dataset is whole
                raise Interrupted(stop.signum, f"interrupted by {stop.name} as the dataset was written; it is "
                                               f"complete ({episodes} episodes): {target}")
        except KeyboardInterrupt:
            if stop.signum is None:
                raise
            done = summary["episodes"] if summary else 0
            raise Interrupted(stop.signum, f"interrupted by {stop.name} after {done} of {episodes} episodes; "
                                           "no dataset was written") from None
    return {**summary, "dataset_id": ds_id, "path": str(target), "root": str(root)}


def _version() -> str:
    from arm6r_gym import __version__

    return __version__


def _record_into(minari, staging: Path, env_id: str, env_kwargs: dict, policy: str, episodes: int, noise: float,
                 seed: int, ds_id: str, ref_episodes: int, progress: bool, allow_env_mismatch: bool = False) -> dict:
    import functools
    import warnings

    from tqdm.auto import tqdm

    from arm6r_gym.agents.evaluate import Interrupted, SignalStop, load_policy
    from arm6r_gym.envs.make import make_env

    t0 = time.perf_counter()
    env = ref_env = collector = None
    done_episodes = 0
    with SignalStop(mode="raise") as stop, _minari_root(staging):
        try:
            stop.check()
            ref_env = make_env(env_id, **env_kwargs)
            # a model is checked against the env (id, arm, spaces) before any episode runs
            model = None if policy in ("planner", "random") else \
                load_policy(policy, ref_env, env_id=env_id, allow_env_mismatch=allow_env_mismatch)
            schema = _probe_schema(ref_env)
            ref_min = _reference_score(ref_env, _Actor("random", ref_env, env_id, 0.0), ref_episodes, stop)
            ref_max = _reference_score(ref_env, _Actor("planner", ref_env, env_id, 0.0), ref_episodes, stop)
            env = make_env(env_id, **env_kwargs)
            collector = minari.DataCollector(env, step_data_callback=functools.partial(InfoView, schema),
                                             record_infos=True)
            actor = _Actor(policy, collector, env_id, noise, model=model)
            returns, successes, steps = [], [], 0
            for k in tqdm(range(episodes), desc=f"dataset {ds_id}", disable=not progress, unit="ep"):
                stop.check()
                total, n, info = _episode(collector, actor, seed + k)
                steps += n
                returns.append(total)
                successes.append(bool(info.get("is_success", False)))
                done_episodes += 1
            stop.check()
            description = _description(policy, noise, episodes, seed)
            with warnings.catch_warnings():
                # nothing to give for these: a local recording, no e-mail, no published code link
                warnings.filterwarnings("ignore", message=r"`(author_email|code_permalink)` is set to None")
                collector.create_dataset(
                    dataset_id=ds_id, eval_env=env_id, algorithm_name=_algorithm_name(policy, noise),
                    author="arm6r-gym (arm6r dataset)", description=description,
                    ref_min_score=ref_min, ref_max_score=ref_max, num_episodes_average_score=ref_episodes,
                    requirements=[f"arm6r-gym>={_version()}"])
            stop.check()
        except KeyboardInterrupt:
            if stop.signum is None:
                raise
            raise Interrupted(stop.signum, f"interrupted by {stop.name} after {done_episodes} of {episodes} "
                                           "episodes; no dataset was written") from None
        finally:
            # closing the collector closes env and removes its temporary storage
            for e in (collector if collector is not None else env, ref_env):
                if e is not None:
                    with contextlib.suppress(Exception):
                        e.close()
    return {"episodes": episodes, "steps": steps, "success_rate": float(np.mean(successes)),
            "mean_return": float(np.mean(returns)), "ref_min_score": ref_min, "ref_max_score": ref_max,
            "ref_episodes": ref_episodes, "policy": policy, "noise": noise, "seed": seed,
            "wall_time_s": time.perf_counter() - t0, "info_keys": sorted(schema)}


def _algorithm_name(policy: str, noise: float) -> str:
    base = {"planner": "arm6r_gym.agents.PlannerPolicy (planner-only reference policy)",
            "random": "uniform random actions"}.get(policy, f"Stable-Baselines3 model {Path(policy).name}")
    return base + (f" + Gaussian action noise, std {noise:g} on the [-1, 1] action, clipped" if noise > 0 else "")


def _description(policy: str, noise: float, episodes: int, seed: int) -> str:
    return (f"{episodes} episodes of {_algorithm_name(policy, noise)}; episode k reset with seed {seed} + k. "
            "Infos: the numeric keys of the env's step info in every entry, neutral values (False, an index's "
            "'none' (ik_branch -1, wall_first_link -2), 0, NaN) where the reset has none. "
            "Recorded by `arm6r dataset` (arm6r-gym).")


# ------------------------------------------------------------------------------ reading

def open_dataset(source: str):
    """A Minari dataset from ``source``: a dataset folder (holding ``data/``), its ``data``
    folder, or a dataset id under the datasets root (``MINARI_DATASETS_PATH``, else
    ``~/.minari/datasets``). FileNotFoundError naming what was looked for."""
    if not isinstance(source, str) or not source:
        raise TypeError(f"a dataset is a path or a Minari dataset id (a string), got {source!r}")
    minari = import_minari()
    path = Path(source).expanduser()
    if path.is_dir():
        data = path / "data" if (path / "data" / "metadata.json").is_file() else path
        if not (data / "metadata.json").is_file():
            raise FileNotFoundError(f"{source}: not a Minari dataset folder (no data/metadata.json)")
        return minari.MinariDataset(data)
    root = datasets_root()
    if not (root / source / "data").is_dir():
        raise FileNotFoundError(f"dataset {source!r}: neither a folder nor a dataset id under {root} "
                                "(set MINARI_DATASETS_PATH to the --out folder it was recorded into)")
    return minari.load_dataset(source)


# ------------------------------------------------------------------------------ offline RL

#: The observation keys an offline learner sees, concatenated in this order: the state vector,
#: then the goal (the layout of d3rlpy's ``GoalConcatWrapper``).
FLAT_KEYS = ("observation", "desired_goal")


def flat_observation(obs: dict, keys: tuple[str, ...] = FLAT_KEYS) -> np.ndarray:
    """``obs[key]`` of each of ``keys`` concatenated along the last axis, as float32: one env
    observation (a vector) or a stack of them (leading axes kept)."""
    missing = [k for k in keys if k not in obs]
    if missing:
        raise ValueError(f"the observation has no {missing[0]!r} (it has {', '.join(obs)}): offline arrays need "
                         "the state vector, obs_mode 'state' or 'state+rgb'")
    return np.concatenate([np.asarray(obs[k], dtype=np.float32) for k in keys], axis=-1)


def offline_arrays(dataset, keys: tuple[str, ...] = FLAT_KEYS) -> dict[str, np.ndarray]:
    """The steps of a Minari dataset (a :class:`minari.MinariDataset`, or a folder or id as
    :func:`open_dataset` takes) as flat arrays, one row per step, episode after episode: the
    layout of D4RL and of d3rlpy's ``MDPDataset(**offline_arrays(ds))``.

    Minari stores T + 1 observations for an episode of T steps (the reset's, then one after
    each step); row t is the step taken from observation t, so each episode gives its first T
    observations (its last one, after the final step, starts no step). Concatenating the
    stored observations whole, as d3rlpy 2.8's ``get_minari`` does, shifts every later
    episode by one row per episode before it.

    Returns ``observations`` (N, d) float32 (:func:`flat_observation` of ``keys``), ``actions``
    (N, a) float32, ``rewards`` (N,) float32, ``terminals`` and ``timeouts`` (N,) bool (the
    episode's terminations and truncations: each episode's last row has one of them)."""
    if isinstance(dataset, str):
        dataset = open_dataset(dataset)
    parts: dict[str, list] = {"observations": [], "actions": [], "rewards": [], "terminals": [], "timeouts": []}
    for ep in dataset.iterate_episodes():
        n = len(ep.actions)
        obs = ep.observations
        if not isinstance(obs, dict):
            raise ValueError(f"episode {ep.id}: expected Dict observations, got {type(obs).__name__}")
        if any(len(v) != n + 1 for v in obs.values()):
            raise ValueError(f"episode {ep.id}: {n} steps need {n + 1} observations (Minari's layout)")
        parts["observations"].append(flat_observation({k: v[:n] for k, v in obs.items()}, keys))
        parts["actions"].append(np.asarray(ep.actions, dtype=np.float32))
        parts["rewards"].append(np.asarray(ep.rewards, dtype=np.float32))
        parts["terminals"].append(np.asarray(ep.terminations, dtype=bool))
        parts["timeouts"].append(np.asarray(ep.truncations, dtype=bool))
    if not parts["actions"]:
        raise ValueError("the dataset has no episodes")
    return {k: np.concatenate(v) for k, v in parts.items()}
