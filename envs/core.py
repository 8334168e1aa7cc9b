"""The Gymnasium environment: a simulator, a robot, a task and an action mode, composed
(panda-gym's ``RobotTaskEnv`` is the model). The task and the mode come from the id's row of
:mod:`arm6r_gym.envs.registry`; nothing here knows which task it runs. The make-time keywords
are the fields of :class:`~arm6r_gym.envs.settings.EnvSettings`, checked by
:mod:`arm6r_gym.envs.validate`."""

from __future__ import annotations

import contextlib
import inspect
import os
import sys
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from arm6r_gym.envs import validate
from arm6r_gym.envs.actions import ACTION_MODES
from arm6r_gym.envs.episode import EpisodeDraws, numpy_scalars
from arm6r_gym.envs.observation import ObservationTable, robot_fields
from arm6r_gym.envs.robot import HOME_HAND_POSITION, SETTLE_TIME, Robot
from arm6r_gym.envs.settings import SIGNATURE, EnvSettings
from arm6r_gym.envs.validate import task_class
from arm6r_gym.kinematics import BRANCH_NAMES

__all__ = ["HOME_HAND_POSITION", "SETTLE_TIME", "Arm6RBallGraspEnv", "Arm6RTaskEnv", "task_class"]


class Arm6RTaskEnv(gym.Env):
    """The six-joint arm, a task and an action mode in PyBullet: a goal-conditioned env.

    ``gym.make("Arm6RBall{Task}{Mode}[Dense]-v0", **keywords)`` makes one. Every keyword, its
    default and its checks: docs/environments/arguments.md (generated from
    :class:`~arm6r_gym.envs.settings.EnvSettings`; the values given are :attr:`settings`).
    The scene, goal, rewards, action modes, observation table, info and episode end:
    docs/environments/ball-grasp.md and the pages of the other tasks.

    Observations are a Dict of ``observation`` (the state vector, laid out by
    :attr:`obs_table`; in ``obs_mode="rgb"`` an ``image`` instead), ``achieved_goal`` and
    ``desired_goal``; each step is judged by the task's vectorised rule, the one
    :meth:`compute_reward` gives HER. The env owns a live PyBullet world: ``copy.deepcopy``
    and ``pickle`` raise ``TypeError`` (pass a constructor, as ``SubprocVecEnv`` takes).
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 20}

    def __init__(self, *args: Any, **keywords: Any) -> None:
        #: the make-time keywords, grouped (the simulator's in ``settings.sim``)
        self.settings = s = EnvSettings.from_call(*args, **keywords)
        #: the camera of image observations, and the factors drawn anew every episode
        self.camera, self.randomization = validate.settings(s, self.metadata["render_modes"])
        if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            # "human" needs a display: without one, say so in this instance's metadata, so
            # Gymnasium's check_env (which makes the env once per declared mode) passes headless
            self.metadata = {**type(self).metadata, "render_modes": ["rgb_array"]}
        task_cls = task_class(s.task)
        task_kwargs = validate.options(f"task {task_cls.__name__}", task_cls, s.task_kwargs, reserved=("sim",))
        validate.task_factors(task_cls, self.randomization)
        mode_kwargs = validate.mode_kwargs(s)
        self.arm, arm_name = validate.arm(s.robot, s.robot_config)
        #: the preset's name ("source" for the default arm), or the YAML's arm name: a model records it
        self.robot_name = s.robot or (self.arm.name if s.robot_config else "source")
        self.q_home = validate.home(self.arm, arm_name)
        self.action_mode = ACTION_MODES[s.action_mode](**mode_kwargs)
        self.render_mode, self.render_size = s.render_mode, (int(s.render_width), int(s.render_height))
        self.terminate_on_success, self.timing_info = s.terminate_on_success, s.timing_info
        self.obs_mode, self.image_size = s.obs_mode, (int(s.image_size[0]), int(s.image_size[1]))
        self.sim = s.sim.build(self.arm, gui=s.render_mode == "human")
        self.robot = Robot(self.arm, self.sim, interpolation=s.interpolation)
        self.task = task_cls(sim=self.sim, reward_type=s.reward_type, ik_penalty=s.ik_penalty, **task_kwargs)
        try:
            self.task.check_reachable(self.arm)
        except ValueError as err:
            self.sim.close()
            raise ValueError(f"{arm_name}: {err}") from None
        #: the layout of the ``observation`` vector: the robot's fields, then the task's
        self.obs_table = ObservationTable(robot_fields(self.arm) + tuple(self.task.obs_fields))
        #: the episode's draws of the randomization, its camera and its noise
        self.draws = EpisodeDraws(self.randomization, self.camera,
                                  {kind: self.obs_table.rows(kind) for kind in ("position", "velocity")})
        self.task.prepare_randomization(self.randomization)
        self.action_space = self.action_mode.space
        self.observation_space = self.obs_table.space(self.obs_mode, self.image_size)
        self._initial_state = self._settled_start()
        self._closed = False

    def _settled_start(self) -> tuple:
        """The start state of every episode: the arm at home, settled under its motors (the
        integral loop has taken up gravity), so an episode's first motion starts without a
        torque jump; the task's objects where a first draw puts them."""
        self.robot.reset(self.q_home)
        self.task.reset(np.random.default_rng(0))
        self.robot.hold(SETTLE_TIME)
        return self.robot.snapshot()

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        validate.reset_options(options)
        super().reset(seed=seed)
        self.robot.restore(self._initial_state)
        info: dict = {"is_success": False, "sim_time": 0.0}
        if self.randomization.enabled:       # draw the episode's world, apply the task's and the simulator's factors
            drawn = self.draws.draw(self.np_random, self.np_random_seed, seed)
            self.task.randomize(drawn)
            self.sim.apply(drawn)
            info["randomization"] = dict(drawn)
        self.task.reset(self.np_random)
        return self._public(self._get_obs()), numpy_scalars(info)

    def step(self, action):
        action = validate.action(action, self.action_space.shape)
        action = self.draws.noisy_action(action, self.action_mode)   # action noise, in the mode's own terms
        with self.robot.metered() as motors:
            info = self.action_mode.apply(action, self.robot)      # act and simulate
        info.update(motors)                                        # what the motors did
        obs, readings = self._observe()                            # observe
        self.task.step_info(readings, info)                        # what the task reports
        info["ik_branch_name"] = BRANCH_NAMES[info["ik_branch"]] if info.get("ik_branch", -1) >= 0 else ""
        achieved, desired = obs["achieved_goal"].astype(float), obs["desired_goal"].astype(float)
        info["is_success"] = success = bool(self.task.is_success(achieved, desired, info))     # judge
        if not self.timing_info:
            info.pop("planning_time", None)
        reward = float(self.task.compute_reward(achieved, desired, info))
        terminated = (success and self.terminate_on_success) or self.action_mode.one_shot
        return self._public(obs), reward, terminated, False, numpy_scalars(info)

    def compute_reward(self, achieved_goal, desired_goal, info):
        """The task's vectorised reward (HER); ``info`` a dict or an array of dicts."""
        return self.task.compute_reward(achieved_goal, desired_goal, info)

    def render(self):
        if self.render_mode == "rgb_array":
            return self.sim.render(*self.render_size)
        return None

    def observe(self) -> dict:
        """The observation of the present state, as :meth:`reset` and :meth:`step` return it."""
        return self._public(self._get_obs())

    def state_vector(self) -> np.ndarray:
        """The state vector of the present state (``observation``'s layout, without observation
        noise) in every ``obs_mode``: what a scripted reference reads where the observation is
        an image alone (``obs_mode="rgb"``)."""
        return self.obs_table.assemble(self._readings())

    @contextlib.contextmanager
    def every_control_period(self, callback: Callable[[], object]):
        """Call ``callback()`` at the end of every control period simulated inside the block,
        e.g. ``frames.append(env.render())`` for a video of the motion within a step."""
        with self.sim.every_control_period(callback):
            yield

    def close(self):
        if not self._closed:
            self._closed = True
            self.sim.close()

    def __reduce_ex__(self, protocol):
        raise TypeError(_NO_COPY)

    def __deepcopy__(self, memo):
        raise TypeError(_NO_COPY)

    # ------------------------------------------------------------------ helpers
    def _readings(self) -> dict[str, np.ndarray]:
        """The present state by observation field, float32 as the vector holds it."""
        q, qd = self.robot.joints()
        T = self.robot.hand_pose()
        return self.obs_table.readings({"joints": q, "joint_velocities": qd, "hand": T[:3, 3], "hand_x": T[:3, 0],
                                        "hand_z": T[:3, 2], "opening": self.robot.gripper_opening(),
                                        **self.task.observe(T)})

    def _observe(self) -> tuple[dict, dict[str, np.ndarray]]:
        """Every reading (the state vector always: the task's report needs it), the image if
        asked; and the readings by field, for the task."""
        readings = self._readings()
        full = {"observation": self.obs_table.assemble(readings),
                "achieved_goal": self.task.achieved_goal().astype(np.float32),
                "desired_goal": np.asarray(self.task.goal, dtype=np.float32)}
        if self.obs_mode != "state":
            full["image"] = self.sim.render(*self.image_size, **self.draws.camera)
        return full, readings

    def _get_obs(self) -> dict:
        return self._observe()[0]

    def _public(self, full: dict) -> dict:
        """What the agent sees: all of it, except the state vector in obs_mode "rgb"; under
        observation noise the state vector with the episode's noise (the goals stay exact: the
        reward is judged on the true state)."""
        if self.obs_mode == "rgb":
            return {k: v for k, v in full.items() if k != "observation"}
        return {**full, "observation": self.draws.noisy_observation(full["observation"])}


# the keywords' signature, from the settings' fields (inspect and help() read it)
Arm6RTaskEnv.__init__.__signature__ = SIGNATURE.replace(  # type: ignore[attr-defined]
    parameters=[inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD), *SIGNATURE.parameters.values()])

#: The name of the first release's class, kept for code that imports it.
Arm6RBallGraspEnv = Arm6RTaskEnv

_NO_COPY = ("an arm6r-gym env owns a live PyBullet world and cannot be copied or pickled; "
            "pass a constructor instead, e.g. lambda: gym.make(env_id, **kwargs) (as SubprocVecEnv "
            "and gymnasium.make_vec take)")
