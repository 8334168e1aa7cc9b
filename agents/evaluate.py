"""Evaluation of any policy with SB3's ``predict`` signature: planner, random or a saved model.

Episode ``i`` is reset with seed ``seed + i``, so two evaluations with the same seed see the
same balls whatever the policy. Seeds are in [0, 2**32 - 1] everywhere (:func:`check_seed`).

SIGINT (Ctrl-C) and SIGTERM stop an evaluation after the running step: the report covers the
episodes done and says so (``interrupted``, ``episodes_requested``); see :class:`SignalStop`,
which the trainer uses too.
"""

from __future__ import annotations

import contextlib
import functools
import gc
import json
import math
import shutil
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np

from arm6r_gym import interrupts
from arm6r_gym.checks import integer
from arm6r_gym.envs.make import check_env_id, make_env
from arm6r_gym.files import atomic_path, atomic_write_text
from arm6r_gym.provenance import provenance

__all__ = ["SEED_MAX", "Interrupted", "RandomPolicy", "SignalStop", "VideoWriteError", "check_seed",
           "children_ignore_sigint", "evaluate", "format_report", "load_policy", "wilson_interval"]

#: The largest seed: every command takes seeds in [0, 2**32 - 1] (NumPy's legacy seeding,
#: which Stable-Baselines3 uses, takes no more).
SEED_MAX = 2**32 - 1


def check_seed(value, name: str = "--seed") -> int:
    """``value`` as a seed in [0, :data:`SEED_MAX`]; else ValueError/TypeError naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer in [0, {SEED_MAX}], got {value!r}")
    if not 0 <= value <= SEED_MAX:
        raise ValueError(f"{name} must be in [0, {SEED_MAX}] (0 to 2**32 - 1), got {value}")
    return int(value)


class Interrupted(Exception):
    """A command stopped by SIGINT or SIGTERM: ``exit_code`` is 128 + the signal's number
    (130, 143), the message one line saying what was kept."""

    def __init__(self, signum: int, message: str):
        super().__init__(message)
        self.signum, self.exit_code = signum, 128 + signum


class SignalStop:
    """SIGINT and SIGTERM as a request to stop, for the ``with`` block (handled in the main
    thread; elsewhere, and for a signal ignored when the block starts, only a stop requested
    through :func:`arm6r_gym.interrupts.request` reaches it). The first signal's number is
    :attr:`signum`; what a signal does depends on :attr:`mode`:

    * ``"flag"``: the first only sets :attr:`signum`, for the work to stop at its next step;
      a second raises KeyboardInterrupt at once (the user insists);
    * ``"raise"``: KeyboardInterrupt at once (after the running import, if one runs: see
      :mod:`arm6r_gym.interrupts`); the work calls :meth:`check` where it begins, and where a
      stop requested from another thread should take effect;
    * ``"hold"``: nothing but :attr:`signum` (while files are being saved).

    A signal that arrived before the block (while the command started, or swallowed by a
    library) is the block's from the start; the block's own goes to the block around it. The
    previous handlers come back when the block ends."""

    def __init__(self, mode: str = "flag"):
        self.signum: int | None = None
        self.mode = mode
        self._previous: dict = {}
        self._scope = None

    def __enter__(self) -> SignalStop:
        self._scope = interrupts.scope()
        self._scope.__enter__()
        interrupts.entered(self)
        self.signum = self.signum or interrupts.take()
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                if signal.getsignal(signum) is not signal.SIG_IGN:
                    self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous.clear()
        interrupts.left(self)
        scope, self._scope = self._scope, None
        scope.__exit__(*exc)

    def _handle(self, signum, frame) -> None:
        retry = interrupts.retried()             # a signal held back by an import, offered again
        interrupts.note(signum)
        first = self.signum is None
        if first:
            self.signum = signum
        if self.mode == "raise" or (self.mode == "flag" and not first and not retry):
            interrupts.interrupt(signum, frame, retry)
        elif retry:
            interrupts.take()                    # this block has it now: no more offers

    def request(self, signum: int) -> None:
        """A stop asked for from another thread (a sweep's trial): as a first signal, except
        that it never raises: a ``"raise"`` block stops at its next :meth:`check`."""
        if self.signum is None:
            self.signum = signum

    def check(self) -> None:
        """KeyboardInterrupt if a signal came (or a stop was requested) and the block raises."""
        if self.signum and self.mode == "raise":
            raise KeyboardInterrupt

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name if self.signum else ""


@contextlib.contextmanager
def children_ignore_sigint():
    """Processes started in the block never see SIGINT (it stays blocked in them), so a
    Ctrl-C, which the terminal sends to every process of the job, reaches only this one,
    which then closes them in order; a SIGINT to this process during the block waits for its
    end (blocked, not lost)."""
    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


class VideoWriteError(OSError):
    """The video could not be written; ``report`` holds the evaluation's results all the same."""

    def __init__(self, message: str, report: dict):
        super().__init__(message)
        self.report = report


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
        goal = np.asarray(observation["desired_goal"])        # in every obs_mode: one (3,), or a batch
        if goal.ndim == 1:
            return self.space.sample(), state
        return np.stack([self.space.sample() for _ in range(goal.shape[0])]), state


def load_policy(spec: str, env, seed: int = 0, env_id: str | None = None, allow_env_mismatch: bool = False):
    """``"planner"``, ``"random"`` or a path to an SB3 ``.zip``; checks spaces against ``env``
    and, where ``env_id`` is given and the zip records what it was trained on (``arm6r train``
    records it, the published models carry it: :mod:`~arm6r_gym.agents.trained_on`), its env
    id, arm and space options against ``env_id`` and ``env`` (ValueError naming both, unless
    ``allow_env_mismatch``)."""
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
    if env_id is not None and not allow_env_mismatch:
        from arm6r_gym.agents.trained_on import mismatch

        problem = mismatch(data, env, env_id)
        if problem:
            raise ValueError(f"{path} {problem}, or pass --allow-env-mismatch to run it there anyway")
    return _load_any(path)


def spaces_compatible(saved, current) -> bool:
    """Same space type, keys, shapes (an image's channels first or last) and dtypes. Box bounds
    may differ: SB3 feeds Box values to the network as they are (it normalises only images),
    so a model trained before a bound was widened still acts correctly."""
    from gymnasium import spaces

    if type(saved) is not type(current):
        return False
    if isinstance(current, spaces.Dict):
        return set(saved.spaces) == set(current.spaces) and all(
            spaces_compatible(saved[k], current[k]) for k in current.spaces)
    if isinstance(current, spaces.Box):
        # an image SB3 trained on with its channels first (VecTransposeImage), which its predict
        # transposes again from the env's channels-last image
        transposed = current.dtype == np.uint8 and len(current.shape) == 3 and \
            saved.shape == (current.shape[-1], *current.shape[:-1])
        return (saved.shape == current.shape or transposed) and saved.dtype == current.dtype
    return saved == current


def _load_any(path: Path):
    """Load an SB3, sb3-contrib or SBX model without knowing which algorithm saved it: the
    policy class stored in the zip decides, and each candidate's ``load`` checks it."""
    import stable_baselines3 as sb3

    # For acting, a model trained with HER needs no replay buffer (and loading one would
    # need the training env): load it with the default buffer class.
    no_her = {"replay_buffer_class": None, "replay_buffer_kwargs": {}}
    module = _policy_module(path)
    if module.startswith("sbx."):
        from arm6r_gym.agents.hyperparams import JAX_ALGOS, algo_class

        name = module.split(".")[1]                   # sbx.sac.policies -> sac
        algo = next((a for a, cls in JAX_ALGOS.items() if cls.lower() == name), None)
        if algo is None:
            raise ValueError(f"{path}: an SBX model of {name!r}, which arm6r-gym does not know "
                             f"(known: {', '.join(JAX_ALGOS)})")
        return algo_class(algo).load(path, device="cpu", custom_objects=no_her)
    candidates = [sb3.PPO, sb3.SAC, sb3.TD3, sb3.A2C, sb3.DDPG]
    try:
        import sb3_contrib

        candidates.append(sb3_contrib.TQC)
    except ImportError:
        pass
    errors = []
    for cls in candidates:
        try:
            return cls.load(path, device="cpu", custom_objects=no_her if cls not in (sb3.PPO, sb3.A2C) else None)
        except Exception as err:  # noqa: BLE001 - a wrong class raises many kinds of error
            errors.append(f"{cls.__name__}: {type(err).__name__}")
    raise ValueError(f"{path}: no Stable-Baselines3 algorithm could load it ({'; '.join(errors)})")


def _policy_module(path: Path) -> str:
    """The module of the policy class an SB3-format zip names ('' where it names none)."""
    import json
    import zipfile

    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
        return str(data.get("policy_class", {}).get("__module__", ""))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile, AttributeError):
        return ""                                     # the loaders below say what is wrong


def evaluate(env_id: str, policy: str = "planner", episodes: int = 100, seed: int = 1000,
             interpolation: str | None = None, n_envs: int = 1, video: str | None = None,
             video_episodes: int = 2, progress: bool = True, env_kwargs: dict | None = None,
             allow_env_mismatch: bool = False) -> dict:
    """Run ``episodes`` episodes and return the statistics (keys of ``arm6r eval --json``,
    with the ``seed``, ``interpolation`` and ``env_kwargs`` it ran with).

    ``interpolation`` (default: ``env_kwargs``' own, else quintic) and ``env_kwargs`` may not
    contradict each other, nor ``env_kwargs``' ``render_mode`` the ``video`` (ValueError naming
    both). SIGINT or SIGTERM stops after the running step: the report then covers the episodes
    done (``interrupted``: the signal's name); :class:`Interrupted` if none was. A video that
    cannot be written raises :class:`VideoWriteError`, which carries the report."""
    check_env_id(env_id)
    episodes = integer("episodes", episodes, 1)
    n_envs = integer("n_envs", n_envs, 1)
    seed = check_seed(seed)
    user_kwargs = dict(env_kwargs or {})
    interpolation = _interpolation(interpolation, user_kwargs)
    if video and user_kwargs.get("render_mode", "rgb_array") != "rgb_array":
        raise ValueError(f"--env-kwargs render_mode {user_kwargs['render_mode']!r} contradicts --video "
                         "(which records 'rgb_array' frames): drop one of them")
    kwargs = {"timing_info": True, **user_kwargs, "interpolation": interpolation}
    ran_with = {"seed": seed, "interpolation": interpolation, **_recorded_kwargs(user_kwargs)}
    if n_envs > 1:
        env = make_env(env_id, **kwargs)
        pol = load_policy(policy, env, seed, env_id=env_id, allow_env_mismatch=allow_env_mismatch)
        sized, image_only = "ball_radius" in env.unwrapped.randomization, env.unwrapped.obs_mode == "rgb"
        env.close()
        if policy == "planner" and sized:
            # the planner reads the episode's ball from its env's task, which a worker process keeps
            raise ValueError("the planner reads each episode's ball radius from its env, which --n-envs above 1 "
                             "runs in other processes: evaluate it with --n-envs 1 where ball_radius is randomized")
        if policy == "planner" and image_only:
            raise ValueError("the planner reads the state vector, which obs_mode 'rgb' leaves out, from its env, which "
                             "--n-envs above 1 runs in other processes: evaluate it with --n-envs 1 (or 'state+rgb')")
        return _evaluate_vec(env_id, pol, policy, episodes, seed, n_envs, kwargs, progress, ran_with)
    if video:
        kwargs = {"render_width": 320, "render_height": 240, **kwargs, "render_mode": "rgb_array"}
    env = make_env(env_id, **kwargs)
    # built from the env that runs: the planner reads the present episode's ball from its task
    pol = load_policy(policy, env, seed, env_id=env_id, allow_env_mismatch=allow_env_mismatch)
    from tqdm.auto import tqdm

    stats = _Stats()
    frames = []
    t0 = time.perf_counter()
    with SignalStop() as stop:
        for i in tqdm(range(episodes), desc=f"eval {env_id}", disable=not progress, unit="ep"):
            obs, _ = env.reset(seed=seed + i)
            record = video is not None and i < video_episodes
            if record:
                frames.append(env.render())
            ep = _Episode()
            with env.unwrapped.every_control_period(lambda: frames.append(env.render())) if record \
                    else contextlib.nullcontext():
                done = False
                while not done and not stop.signum:
                    action, _ = pol.predict(obs, deterministic=True)
                    obs, reward, term, trunc, info = env.step(action)
                    ep.add(reward, info)
                    done = term or trunc
            if not done:
                break
            stats.add(ep, info)
    wall = time.perf_counter() - t0
    env.close()
    report = _finish(stats, stop, env_id, policy, wall, episodes, ran_with)
    if video and frames and (not stop.signum or stats.n >= min(video_episodes, episodes)):
        try:
            _write_video(video, frames, fps=int(round(1.0 / kwargs.get("control_period", 0.05))))
        except OSError as err:
            raise VideoWriteError(str(err), report) from None
        except KeyboardInterrupt:                      # a signal while it was written: no video, the results stand
            if not interrupts.arrived():
                raise
            name = signal.Signals(interrupts.arrived()).name
            raise VideoWriteError(f"interrupted by {name} while writing {video}: no video written; the results "
                                  "above are complete", report) from None
    return report


def _recorded_kwargs(env_kwargs: dict) -> dict:
    """``{"env_kwargs": ...}`` as the report records them: a randomize file as the factor ranges
    it held (what ran, which ``gym.make`` takes back as they are), and the file's absolute path
    beside them (``randomize_file``)."""
    spec = env_kwargs.get("randomize")
    if not isinstance(spec, (str, Path)):
        return {"env_kwargs": env_kwargs}
    from arm6r_gym.envs.randomize import PRESETS, Randomization

    if str(spec) in PRESETS:
        return {"env_kwargs": env_kwargs}
    ranges = {name: [low, high] for name, (low, high) in Randomization(spec).ranges.items()}
    return {"env_kwargs": {**env_kwargs, "randomize": ranges},
            "randomize_file": str(Path(spec).expanduser().absolute())}


def _interpolation(flag: str | None, env_kwargs: dict) -> str:
    """The interpolation an evaluation runs with: the flag's, else env_kwargs', else quintic."""
    given = env_kwargs.pop("interpolation", None)
    if flag is not None and given is not None and given != flag:
        raise ValueError(f"--env-kwargs interpolation {given!r} contradicts --interpolation {flag!r}: "
                         "give the interpolation once")
    return flag or given or "quintic"


def _finish(stats, stop: SignalStop, env_id, policy, wall, episodes, ran_with) -> dict:
    if stop.signum and stats.n == 0:
        raise Interrupted(stop.signum, f"interrupted by {stop.name} before the first episode ended; "
                                       "nothing to report")
    report = {**stats.report(env_id, policy, wall), **ran_with}
    if stop.signum:
        report.update(interrupted=stop.name, episodes_requested=episodes)
    return report


def _evaluate_vec(env_id, pol, policy_name, episodes, seed, n_envs, kwargs, progress, ran_with):
    """As the loop of :func:`evaluate`, in ``n_envs`` worker processes: episode ``i`` still
    resets with ``seed + i`` (each env, its episode done, takes the next index and is reset with
    its seed; SB3's own reset of a finished env, unseeded, is replaced), and the episodes are
    counted in index order, so the figures are those of ``--n-envs 1`` (the planner's and a
    model's; random actions are drawn in the order the envs step)."""
    from tqdm.auto import tqdm

    from arm6r_gym.agents.vec import ReportingSubprocVecEnv

    with children_ignore_sigint():
        venv = ReportingSubprocVecEnv([functools.partial(make_env, env_id, **kwargs) for _ in range(n_envs)],
                                      start_method="spawn")
    done: dict[int, tuple[_Episode, dict]] = {}       # episode index -> (episode, its last info)
    try:
        venv.seed(seed)                                # env k's first episode: index k, seed + k
        obs = venv.reset()
        playing = [k if k < episodes else None for k in range(n_envs)]
        next_index = n_envs
        running = [_Episode() for _ in range(n_envs)]
        t0 = time.perf_counter()
        bar = tqdm(total=episodes, desc=f"eval {env_id}", disable=not progress, unit="ep")
        with SignalStop() as stop:
            while len(done) < episodes and not stop.signum:
                actions, _ = pol.predict(obs, deterministic=True)
                obs, rewards, dones, infos = venv.step(actions)
                for k in range(n_envs):
                    running[k].add(rewards[k], infos[k])
                    if not dones[k]:
                        continue
                    if playing[k] is not None:
                        done[playing[k]] = (running[k], infos[k])
                        bar.update(1)
                    running[k] = _Episode()
                    playing[k] = next_index if next_index < episodes else None
                    next_index += 1
                    if playing[k] is not None:
                        (first, _), = venv.env_method("reset", seed=seed + playing[k], indices=[k])
                        _put(obs, k, first)
        bar.close()
    finally:
        venv.close()
    stats = _Stats()
    for i in sorted(done):
        stats.add(*done[i])
    return _finish(stats, stop, env_id, policy_name, time.perf_counter() - t0, episodes, ran_with)


def _put(batch, k: int, obs) -> None:
    """Row ``k`` of a VecEnv's batched observation (a dict of arrays, or an array) set to ``obs``."""
    if isinstance(batch, dict):
        for key, value in obs.items():
            batch[key][k] = value
    else:
        batch[k] = obs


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
        ("env", r["env_id"]), ("policy", r["policy"]),
        ("episodes", f"{r['episodes']} of {r['episodes_requested']} (interrupted by {r['interrupted']})"
         if r.get("interrupted") else r["episodes"]),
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
    """Write the frames as a GIF or MP4, atomically; OSError with one line if that fails.

    A writer that fails (a full disk) leaves imageio's plugin to fail again when it is
    collected, which Python would print as a traceback after the error: that second report
    of the same failure is dropped."""
    import imageio.v2 as imageio

    path = Path(path)
    hook = sys.unraisablehook
    sys.unraisablehook = lambda unraisable: None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_path(path, suffix=path.suffix.lower()) as tmp:
            if path.suffix.lower() == ".gif":
                imageio.mimsave(tmp, frames[::2], duration=2.0 / fps, loop=0)
            else:
                imageio.mimsave(tmp, frames, fps=fps, macro_block_size=8)
    except OSError as err:
        # ffmpeg's writer reports a full disk as a broken pipe followed by its command line
        why = err.strerror or " ".join(str(err).split("FFMPEG COMMAND")[0].split())
        with contextlib.suppress(OSError):
            if shutil.disk_usage(path.parent).free < 2**20 and "space" not in why:
                why += "; the disk is full"
        message = f"{path}: cannot write the video ({why}); the results above are complete"
    else:
        message = None
    finally:
        gc.collect()
        sys.unraisablehook = hook
    if message:
        raise OSError(message)


def write_json(report: dict, path: str | Path) -> None:
    """The report as ``arm6r eval --json`` writes it, with its ``provenance`` (the commit,
    the package versions and the machine: :func:`arm6r_gym.provenance.provenance`), atomically."""
    atomic_write_text(path, json.dumps({**report, "provenance": provenance()}, indent=2, default=str) + "\n")
