"""The ``arm6r`` command line: thin subcommands over library functions.

Every subcommand is a function ``cmd_<name>(args) -> int`` that tests can call directly;
``main(argv)`` parses and dispatches. Seeds are in [0, 2**32 - 1] everywhere; a command that
writes holds its output's lock while it runs (:func:`arm6r_gym.files.hold_lock`); ``train``
and ``eval`` stop on SIGINT or SIGTERM after saving what they did, and exit 130 or 143. The
handlers are installed before anything heavy loads (:mod:`arm6r_gym.interrupts`): a signal in
a command's first second (while JAX, torch or Minari import) stops it as one later does, with
one line and 130 or 143, never a traceback, a lost Ctrl-C or an output written as if complete.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import signal
import sys

from arm6r_gym import __version__, interrupts

__all__ = ["build_parser", "main"]


def cmd_bench(args: argparse.Namespace) -> int:
    from arm6r_gym.apps import bench

    if args.n < 1:
        raise ValueError(f"--n must be a positive integer, got {args.n}")
    sections = ["kinematics", "env", "tasks", "accuracy"] if args.only == "all" else [args.only]
    for section in sections:
        if section == "soak":
            print(bench.soak(progress=not args.quick))
        if section == "compare":
            print(bench.format_table(bench.bench_compare(args.others_python, steps=200 if args.quick else 2000),
                                     "Beside panda-gym and Gymnasium-Robotics"))
        if section == "accuracy":
            print(bench.accuracy_report())
        if section == "kinematics":
            rows = bench.bench_kinematics(n_batch=args.n)
            print(bench.format_table(rows, "Kinematics and planning"))
        elif section == "env":
            print(bench.format_table(bench.bench_env(quick=args.quick), "Simulator and environments"))
        elif section == "tasks":
            print(bench.format_table(bench.bench_tasks(quick=args.quick), "Every task beside the ball grasp"))
        elif section == "train":
            print(bench.format_table(bench.bench_train(quick=args.quick), "The learner's decisions per second, "
                                     "one core"))
            print()
            print(bench.format_table(bench.bench_vector(quick=args.quick), "Two envs on two cores"))
        print()
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    from arm6r_gym.agents.evaluate import Interrupted
    from arm6r_gym.agents.train import TrainArgs, train

    targs = TrainArgs(env=args.env, algo=args.algo, out=args.out, timesteps=args.timesteps,
                      seed=args.seed, n_envs=args.n_envs, hp=args.hp, interpolation=args.interpolation,
                      max_minutes=args.max_minutes, force=args.force, resume=args.resume,
                      progress=not args.no_progress, checkpoint_freq=args.checkpoint_freq,
                      config=args.config, allow_empty_buffer=args.allow_empty_buffer,
                      log_every=args.log_every, resume_or_start=args.resume_or_start, robot=args.robot)
    try:
        run = train(targs, argv=["arm6r", *sys.argv[1:]] if args.argv is None else args.argv)
    except Interrupted as stopped:
        print(f"arm6r train: {stopped}", file=sys.stderr)
        return stopped.exit_code
    print(f"run folder: {run}")
    return 0


def cmd_dataset(args: argparse.Namespace) -> int:
    from arm6r_gym.agents.dataset import record_dataset
    from arm6r_gym.agents.evaluate import Interrupted

    try:
        s = record_dataset(args.env, policy=args.policy, episodes=args.episodes, out=args.out, noise=args.noise,
                           seed=args.seed, force=args.force, name=args.name, ref_episodes=args.ref_episodes,
                           progress=not args.no_progress, command=" ".join(["arm6r", *sys.argv[1:]]),
                           allow_env_mismatch=args.allow_env_mismatch)
    except Interrupted as stopped:
        print(f"arm6r dataset: {stopped}", file=sys.stderr)
        return stopped.exit_code
    rows = [("dataset", s["dataset_id"]), ("path", s["path"]), ("env", args.env), ("policy", s["policy"]),
            ("noise (std, normalised action)", f"{s['noise']:g}"),
            ("episodes / steps",
             f"{s['episodes']} / {s['steps']} (seeds {s['seed']} to {s['seed'] + s['episodes'] - 1})"),
            ("success rate", f"{100 * s['success_rate']:.1f}%"), ("mean return", f"{s['mean_return']:.3f}"),
            ("ref min / max score (random / planner)",
             f"{s['ref_min_score']:.3f} / {s['ref_max_score']:.3f} ({s['ref_episodes']} episodes each)"),
            ("wall time", f"{s['wall_time_s']:.1f} s")]
    w = max(len(a) for a, _ in rows)
    print("\n".join(f"{a:<{w}}  {b}" for a, b in rows))
    print(f"load: MINARI_DATASETS_PATH={s['root']} python -c \"import minari; "
          f"d = minari.load_dataset('{s['dataset_id']}')\"")
    return 0


def _locks(*paths: str | None) -> contextlib.ExitStack:
    """The outputs' locks (:func:`arm6r_gym.files.hold_lock`), held until the stack closes."""
    from arm6r_gym.files import hold_lock

    stack = contextlib.ExitStack()
    with stack:
        for path in paths:
            if path:
                stack.enter_context(hold_lock(path, "output"))
        return stack.pop_all()


def _positive(option: str, value: int) -> int:
    from arm6r_gym.checks import integer

    return integer(option, value, 1)


def _seed(value: int) -> int:
    from arm6r_gym.agents.evaluate import check_seed

    return check_seed(value)


def _mapping(option: str, text: str | None) -> dict:
    """A YAML/JSON mapping given on the command line ({} for None); ValueError naming the option."""
    if text is None:
        return {}
    import yaml

    from arm6r_gym.yamlfile import parse_yaml

    try:
        value = parse_yaml(text)                 # 1e-3 a number, as in --hp and the YAML files
    except yaml.YAMLError as err:
        raise ValueError(f"{option}: not YAML/JSON: {str(err).splitlines()[0]}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{option} must be a mapping such as '{{reward_type: dense}}', got {text[:80]!r}")
    return value


def cmd_eval(args: argparse.Namespace) -> int:
    from arm6r_gym.agents.evaluate import (
        Interrupted,
        SignalStop,
        VideoWriteError,
        evaluate,
        format_report,
        write_json,
    )
    from arm6r_gym.files import check_output

    def check_outputs():
        if args.json:
            check_output(args.json, args.force, (".json",))
        if args.video:
            check_output(args.video, args.force, (".gif", ".mp4"))

    seed = _seed(args.seed)
    _positive("--episodes", args.episodes)
    _positive("--n-envs", args.n_envs)
    env_kwargs = _mapping("--env-kwargs", args.env_kwargs) or {}
    if args.randomize is not None:
        if "randomize" in env_kwargs:
            raise ValueError("--randomize and --env-kwargs' randomize both given: give it once")
        from arm6r_gym.envs.randomize import Randomization

        Randomization(args.randomize)                 # a bad preset, file or factor fails now, naming it
        env_kwargs["randomize"] = args.randomize
    if args.robot is not None:
        if env_kwargs.get("robot", args.robot) != args.robot:
            raise ValueError("--robot and --env-kwargs' robot differ: give it once")
        env_kwargs["robot"] = args.robot
    # Outputs are checked before any episode runs: a bad path fails in a second, not after the run;
    # again once their locks are held (another writer may have just finished)
    check_outputs()
    with _locks(args.json, args.video):
        check_outputs()
        video_error = None
        try:
            report = evaluate(args.env, policy=args.policy, episodes=args.episodes, seed=seed,
                              interpolation=args.interpolation, n_envs=args.n_envs, video=args.video,
                              progress=not args.no_progress, env_kwargs=env_kwargs,
                              allow_env_mismatch=args.allow_env_mismatch)
        except Interrupted as stopped:
            print(f"arm6r eval: {stopped}", file=sys.stderr)
            return stopped.exit_code
        except VideoWriteError as err:               # the results first, then the one line
            report, video_error = err.report, err
        with SignalStop(mode="hold") as late:        # the table and the JSON are written whole
            print(format_report(report))
            if args.json:
                write_json(report, args.json)
    if video_error is not None:
        if interrupts.arrived():                     # stopped while the video was written
            print(f"arm6r eval: {video_error}", file=sys.stderr)
            return 128 + interrupts.arrived()
        raise OSError(str(video_error))
    if report.get("interrupted"):
        print(f"arm6r eval: interrupted by {report['interrupted']} after {report['episodes']} of "
              f"{report['episodes_requested']} episodes; the table covers those", file=sys.stderr)
        return 128 + signal.Signals[report["interrupted"]].value
    if late.signum:
        print(f"arm6r eval: interrupted by {late.name} as the results were written; they are complete "
              f"({report['episodes']} episodes)", file=sys.stderr)
        return 128 + late.signum
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    _seed(args.seed)
    _check_out(args.out, (".png",), args.force)
    with _locks(args.out):
        return _plot(args)


def _plot(args: argparse.Namespace) -> int:
    from arm6r_gym.apps.experiments import plot_trajectory, scenario_from_seed, scenario_from_yaml

    _check_out(args.out, (".png",), args.force)
    if args.what == "curves":
        from arm6r_gym.agents.curves import plot_learning_curves

        if args.study:
            from arm6r_gym.agents.curves import plot_study

            print(f"wrote {plot_study(args.study, args.out)}")
            return 0
        if not args.runs:
            raise ValueError("plot curves needs --runs RUN_FOLDER [RUN_FOLDER ...] or --study SWEEP_FOLDER")
        print(f"wrote {plot_learning_curves(args.runs, args.out)}")
        return 0
    sc = scenario_from_yaml(args.via) if args.via else scenario_from_seed(args.seed)
    methods = ("cubic", "quintic", "spline") if args.spline else ("cubic", "quintic")
    print(f"wrote {plot_trajectory(sc, args.out, joint=args.joint, dt=args.dt, methods=methods)}")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    import json

    from arm6r_gym.apps.experiments import compare_planners, format_comparison
    from arm6r_gym.files import atomic_write_text

    _seed(args.seed)
    if args.n < 1:
        raise ValueError(f"--n must be >= 1, got {args.n}")
    if args.json:
        _check_out(args.json, (".json",), args.force)
    with _locks(args.json):
        results = compare_planners(n=args.n, seed=args.seed, progress=not args.no_progress)
        print(format_comparison(results))
        if args.json:
            atomic_write_text(args.json, json.dumps(results, indent=2) + "\n")
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from arm6r_gym.apps.demo import make_demo

    _seed(args.seed)
    _check_out(args.out, (".gif", ".mp4"), args.force)
    with _locks(args.out):
        _check_out(args.out, (".gif", ".mp4"), args.force)
        summary = make_demo(args.out, interpolation=args.interpolation, seed=args.seed)
    print(f"wrote {summary['path']} ({summary['frames']} frames, grasp "
          f"{'succeeded' if summary['success'] else 'failed'})")
    return 0


def cmd_gui(args: argparse.Namespace) -> int:
    from arm6r_gym.apps.gui import run_gui

    _seed(args.seed)
    return run_gui(robot_config=args.robot_config, control_period=args.control_period,
                   exit_after=args.exit_after, screenshot=args.screenshot, ball_seed=args.seed, task=args.task)


def cmd_sweep(args: argparse.Namespace) -> int:
    import json

    from arm6r_gym.agents.study import format_study
    from arm6r_gym.agents.sweep import run_sweep

    study = run_sweep(args.spec, args.out, address=args.address, resume=args.resume,
                      max_concurrent=args.max_concurrent, report=args.report, force_spec=args.force_spec)
    print(format_study(study))
    print(json.dumps({"study": f"{args.out}/study.json", "wall_time_s": round(study["wall_time_s"], 1),
                      "complete": study["complete"]}))
    if study["interrupted_by"]:                   # the shell's code for death by that signal: 130, 143
        return 128 + signal.Signals[study["interrupted_by"]].value
    return 0 if study["complete"] else 1          # a trial failed or did not finish


def cmd_urdf(args: argparse.Namespace) -> int:
    from pathlib import Path

    from arm6r_gym.files import atomic_write_text, check_output
    from arm6r_gym.robot import Arm6R
    from arm6r_gym.sim.urdf import build_urdf

    check_output(args.out, args.force, (".urdf",))
    if args.robot and args.robot_config:
        raise ValueError("give --robot or --robot-config, not both")
    arm = Arm6R.preset(args.robot) if args.robot else (
        Arm6R.from_yaml(args.robot_config) if args.robot_config else Arm6R.default())
    srdf = str(Path(args.out).with_suffix(".srdf")) if args.srdf else None
    if srdf:
        check_output(srdf, args.force, (".srdf",))
    with _locks(args.out, srdf):
        atomic_write_text(args.out, build_urdf(arm))
        if srdf:
            from arm6r_gym.envs.robot import home_joints
            from arm6r_gym.sim.srdf import build_srdf

            atomic_write_text(srdf, build_srdf(arm, home_joints(arm), samples=args.srdf_samples))
    print(f"wrote {args.out} ({arm.name}: 6 revolute joints with limits, 2 prismatic fingers, inertias)"
          + (f" and {srdf} (MoveIt: arm chain, home state, gripper end effector, "
             f"{args.srdf_samples} collision samples)" if srdf else ""))
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    from pathlib import Path

    from arm6r_gym.agents.export import export_episode
    from arm6r_gym.files import check_output
    from arm6r_gym.ros import write_bag, write_message

    check_output(args.out, args.force, (".yaml", ".yml", ".json"))
    if args.bag and Path(args.bag).exists() and not args.force:
        raise FileExistsError(f"{args.bag} exists; pass --force to overwrite it")
    env_kwargs = {"interpolation": args.interpolation} if args.interpolation else {}
    out = export_episode(args.env, policy=args.policy, seed=_seed(args.seed), robot=args.robot, env_kwargs=env_kwargs)
    with _locks(args.out):
        write_message(out.message, args.out)
    if args.bag:
        write_bag(out.message, args.bag, topic=args.topic, force=args.force)
    points = out.message["points"]
    last = points[-1]["time_from_start"]
    print(f"wrote {args.out}{' and ' + args.bag if args.bag else ''}: {len(points)} points over "
          f"{last['sec'] + last['nanosec'] * 1e-9:.2f} s, joints {', '.join(out.message['joint_names'])}; "
          f"episode {'succeeded' if out.success else 'failed'} in {out.steps} steps")
    return 0


def _check_out(path: str, suffixes: tuple[str, ...], force: bool) -> None:
    from arm6r_gym.files import check_output

    check_output(path, force, suffixes)


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--env", default="Arm6RBallGraspViaPoint-v0",
                   help="environment id (default Arm6RBallGraspViaPoint-v0)")
    p.add_argument("--interpolation", choices=["cubic", "quintic", "spline"], default=None,
                   help="joint trajectory: the source's cubic or quintic, or the C² spline (default: quintic, "
                        "or the one env_kwargs names; an explicit flag env_kwargs contradicts is refused)")
    p.add_argument("--seed", type=int, default=0, help="random seed, 0 to 2**32 - 1")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _add_robot(p: argparse.ArgumentParser) -> None:
    from arm6r_gym.robot import PRESETS

    p.add_argument("--robot", choices=PRESETS, default=None,
                   help="robot preset (default: the source's arm, or the one env_kwargs names)")


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows "(default: X)" only where the help text does not already say its default and
    the default is worth showing (not None, False or an empty string or list)."""

    def _get_help_string(self, action):
        text = action.help or ""
        d = action.default
        if "default" in text.lower() or d is None or d is False or d is argparse.SUPPRESS or d in ("", []):
            return text
        return super()._get_help_string(action)


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _nonnegative_int(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def build_parser() -> argparse.ArgumentParser:
    from arm6r_gym.agents.hyperparams import ALGOS
    from arm6r_gym.envs import registry  # the task names; imports no Gymnasium

    parser = argparse.ArgumentParser(
        prog="arm6r", description="arm6r-gym: the six-joint arm of a published study as Gymnasium environments.",
        formatter_class=_HelpFormatter)
    parser.add_argument("--version", action="version", version=f"arm6r-gym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    #: every command's parser, by name (argparse keeps them private)
    parser.commands = sub.choices

    p = sub.add_parser("bench", help="print the benchmark tables (ratios against same-run references)",
                       formatter_class=_HelpFormatter)
    p.add_argument("--only", choices=["all", "kinematics", "env", "tasks", "accuracy", "soak", "compare", "train"],
                   default="kinematics",
                   help="which table to print (soak: long random-action runs, RSS and non-finite counts; compare: "
                        "EEDelta beside panda-gym and Fetch; train: the learner's decisions per second by "
                        "backend and settings, minutes; none of these three is part of all)")
    p.add_argument("--others-python", default=None, metavar="PYTHON",
                   help="for --only compare: an interpreter with panda-gym, gymnasium-robotics, mujoco<3.4 "
                        "(default: this one, with the 'compare' extra)")
    p.add_argument("--n", type=int, default=100_000, help="batch size for the batched IK/FK figures")
    p.add_argument("--quick", action="store_true", help="shorter environment runs (noisier figures)")
    p.set_defaults(func=cmd_bench)

    fmt = _HelpFormatter
    p = sub.add_parser("train", help="train a Stable-Baselines3 agent", formatter_class=fmt,
                       description="A resume takes the command as given: an option it leaves out takes the run's "
                                   "recorded value, one it gives must equal it (only --timesteps, --max-minutes, "
                                   "--checkpoint-freq, --log-every, --no-progress and --allow-empty-buffer may "
                                   "change). SIGINT/SIGTERM save the model and a checkpoint, then exit 130/143.")
    _add_common(p)
    _add_robot(p)
    # not given (None): a new run takes the defaults, a resume the run's recorded values
    p.set_defaults(env=None, seed=None)
    p.add_argument("--algo", choices=ALGOS, default=None,
                   help="algorithm (default sac): Stable-Baselines3's on torch, or SBX's on JAX (sbx_*, the "
                        "'jax' extra)")
    p.add_argument("--out", default="", help="run folder (default runs/ALGO_ENV_sSEED)")
    p.add_argument("--timesteps", type=_positive_int, default=None,
                   help="total environment steps of the run (a resume continues up to it)")
    p.add_argument("--n-envs", type=_positive_int, default=None, help="override the number of parallel envs")
    p.add_argument("--hp", nargs="*", action="extend", default=[], metavar="KEY=VALUE",
                   help="override hyperparameters, YAML-typed (e.g. learning_rate=3e-4); a repeated --hp adds to "
                        "the earlier ones")
    p.add_argument("--max-minutes", type=float, default=None,
                   help="stop after this much wall time, minutes (a positive number; leave it out for no limit), "
                        "in total over the run's calls (a --resume gets what the earlier calls left)")
    p.add_argument("--checkpoint-freq", type=_positive_int, default=10_000, help="checkpoint every N steps")
    p.add_argument("--config", default=None, help="hyperparameter YAML (default configs/train/ALGO.yml)")
    p.add_argument("--log-every", type=_nonnegative_int, default=5_000, metavar="N",
                   help="print SB3's table on stderr at most every N steps (0: never; progress.csv has every row)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing run folder (only one this trainer made)")
    p.add_argument("--resume", action="store_true",
                   help="continue from the run folder's newest good checkpoint to --timesteps in total")
    p.add_argument("--resume-or-start", action="store_true",
                   help="resume if the run folder has a checkpoint, else start the run (for requeued jobs: one "
                        "command for the first call and every later one)")
    p.add_argument("--allow-empty-buffer", action="store_true",
                   help="with --resume: go on even if the checkpoint's replay buffer is missing")
    p.set_defaults(func=cmd_train, argv=None)

    p = sub.add_parser("eval", help="evaluate a policy (planner, random, or a model .zip)",
                       formatter_class=fmt)
    _add_common(p)
    _add_robot(p)
    p.set_defaults(seed=1000)
    p.add_argument("--policy", default="planner", help="planner | random | PATH.zip")
    p.add_argument("--episodes", type=int, default=100, help="number of episodes")
    p.add_argument("--n-envs", type=int, default=1, help="parallel environments (SubprocVecEnv)")
    p.add_argument("--json", default=None, metavar="PATH", help="write the results as JSON")
    p.add_argument("--video", default=None, metavar="PATH", help="GIF or MP4 of the first episodes")
    p.add_argument("--env-kwargs", default=None, metavar="YAML",
                   help="gym.make keywords as a YAML/JSON mapping, e.g. "
                        "'{action_mode_kwargs: {unreachable: stay}}'")
    p.add_argument("--allow-env-mismatch", action="store_true",
                   help="evaluate a model zip on another env id, arm or space options than those it records it "
                        "was trained on")
    p.add_argument("--randomize", default=None, metavar="PRESET|FILE",
                   help="domain randomization: none, mild, strong, or a YAML file of factor ranges")
    p.add_argument("--force", action="store_true", help="overwrite existing --json/--video files")
    p.set_defaults(func=cmd_eval)

    p = sub.add_parser("dataset", help="record a Minari offline-RL dataset (planner, noisy planner, random, model)",
                       formatter_class=fmt,
                       description="Records whole episodes with Minari's DataCollector into the dataset "
                                   "arm6r/<task>-<mode>-<reward>/<variant>-v0 under --out (variant: expert for the "
                                   "planner, medium with --noise, random, model-<stem> for a zip; --name overrides "
                                   "it). Episode k resets with seed --seed + k. Needs the minari extra.")
    p.add_argument("--env", default="Arm6RBallGraspViaPoint-v0",
                   help="environment id (default Arm6RBallGraspViaPoint-v0)")
    p.add_argument("--policy", default="planner", help="planner | random | PATH.zip")
    p.add_argument("--episodes", type=int, default=100, help="number of episodes to record")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="datasets root: the dataset goes to DIR/<dataset id>/ (default: $MINARI_DATASETS_PATH, else "
                        "~/.minari/datasets, where Minari looks)")
    p.add_argument("--noise", type=float, default=0.0, metavar="EPS",
                   help="Gaussian action noise, std EPS on the action normalised to [-1, 1], then clipped to the box "
                        "(default 0; the planner with noise is the 'medium' variant)")
    p.add_argument("--seed", type=int, default=0, help="episode k resets with seed SEED + k, 0 to 2**32 - 1")
    p.add_argument("--name", default=None, help="the variant part of the dataset id (default: expert, medium, random "
                                                "or model-<stem>)")
    p.add_argument("--ref-episodes", type=int, default=100, metavar="N",
                   help="episodes of random actions and of the planner that give the reference min/max scores")
    p.add_argument("--allow-env-mismatch", action="store_true",
                   help="record a model zip on another env id, arm or space options than those it records it "
                        "was trained on")
    p.add_argument("--force", action="store_true", help="replace an existing dataset (only one arm6r dataset made)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_dataset)

    p = sub.add_parser("plot", help="figures of the source's results", formatter_class=fmt)
    p.add_argument("what", choices=["trajectory", "curves"], help="trajectory: joint angle/velocity/"
                   "acceleration, cubic beside quintic; curves: learning curves of run folders")
    p.add_argument("--runs", nargs="*", default=[], help="run folders (for curves)")
    p.add_argument("--study", default=None, metavar="SWEEP_FOLDER",
                   help="for curves: a sweep's configurations, mean across seeds with 95%% bands")
    p.add_argument("--out", required=True, help="PNG file to write")
    p.add_argument("--joint", type=int, default=3, help="joint to plot (1-6)")
    p.add_argument("--via", default=None, metavar="YAML",
                   help="via-points file (times + joints_deg or poses); default: the reference policy's "
                        "ball-grasp scenario for --seed")
    p.add_argument("--seed", type=int, default=0, help="ball of the ball-grasp scenario")
    p.add_argument("--dt", type=float, default=0.05, help="sampling period, s (the source's 50 ms)")
    p.add_argument("--spline", action="store_true", help="add a third column: the C² cubic spline")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("compare-planners", help="cubic vs quintic vs spline executed in PyBullet and in the env",
                       formatter_class=fmt)
    p.add_argument("--n", type=int, default=100, help="number of random ball-grasp scenarios")
    p.add_argument("--seed", type=int, default=0, help="seed of the first scenario")
    p.add_argument("--json", default=None, metavar="PATH", help="write the results as JSON")
    p.add_argument("--force", action="store_true", help="overwrite an existing JSON file")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("demo", help="headless GIF/MP4 of the reference ball grasp", formatter_class=fmt)
    p.add_argument("--out", required=True, help="GIF or MP4 file to write")
    p.add_argument("--interpolation", choices=["cubic", "quintic", "spline"], default="quintic",
                   help="joint trajectory")
    p.add_argument("--seed", type=int, default=0, help="ball position seed")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("sweep", help="many training runs on Ray Tune (embedded on 127.0.0.1, or a cluster)",
                       formatter_class=fmt)
    p.add_argument("spec", help="sweep spec YAML: envs, algos, seeds, timesteps, max_minutes, hp, env_kwargs")
    p.add_argument("--out", required=True, help="sweep folder: runs/, study.json, study.md")
    p.add_argument("--address", default=None, help="join an existing Ray cluster (ray start --head ...)")
    p.add_argument("--resume", action="store_true", help="continue a sweep: finished trials are not rerun")
    p.add_argument("--max-concurrent", type=_positive_int, default=None,
                   help="trials at once, one CPU each (default: as many as cores)")
    p.add_argument("--report", action="store_true",
                   help="train nothing: rewrite study.json/study.md from the run folders as they are "
                        "(e.g. the small files kept under results/sweeps/)")
    p.add_argument("--force-spec", action="store_true",
                   help="with --resume: accept a spec that differs from the sweep's spec.yml (the old one is "
                        "kept as spec.N.yml; study.json marks runs whose config.yml differs from the new one)")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("urdf", help="export the URDF generated from a robot config (ROS, MoveIt, other simulators)",
                       formatter_class=fmt)
    _add_robot(p)
    p.add_argument("--robot-config", default=None, help="robot YAML (default: the source's arm)")
    p.add_argument("--out", required=True, help="URDF file to write")
    p.add_argument("--srdf", action="store_true", help="also write MoveIt's SRDF beside it (same name, .srdf)")
    p.add_argument("--srdf-samples", type=_positive_int, default=10_000,
                   help="random joint states sampled for the SRDF's disabled collision pairs")
    p.add_argument("--force", action="store_true", help="overwrite existing files")
    p.set_defaults(func=cmd_urdf)

    p = sub.add_parser("export", help="one episode's plans as a ROS 2 trajectory_msgs/JointTrajectory "
                                      "(YAML/JSON, rosbag2 MCAP)", formatter_class=fmt)
    _add_common(p)
    _add_robot(p)
    p.add_argument("--policy", default="planner", help="planner | PATH.zip")
    p.add_argument("--out", required=True, help="message file to write: .yaml, .yml or .json")
    p.add_argument("--bag", default=None, metavar="FOLDER", help="also write a rosbag2 (MCAP) folder")
    p.add_argument("--topic", default="/scaled_joint_trajectory_controller/joint_trajectory",
                   help="the bag's topic")
    p.add_argument("--force", action="store_true", help="overwrite existing outputs")
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("gui", help="the source's interactive simulator in the PyBullet GUI",
                       formatter_class=fmt)
    p.add_argument("--robot-config", default=None, help="robot YAML (default: the source's arm)")
    p.add_argument("--control-period", type=float, default=0.05, help="setpoint period, s")
    p.add_argument("--exit-after", type=float, default=None, metavar="SECONDS", help="quit after this long")
    p.add_argument("--screenshot", default=None, metavar="PNG", help="save the screen just before quitting")
    p.add_argument("--seed", type=int, default=0, help="seed of the ball positions")
    p.add_argument("--task", default="Grasp", choices=list(registry.TASKS),
                   help="the ball task the 'go' button runs with its reference planner (default: Grasp)")
    p.set_defaults(func=cmd_gui)
    return parser


#: What a command a signal stopped before it could say so itself leaves, after "arm6r COMMAND:
#: interrupted by SIGINT": the words the command's own line has for the same moment.
_STOPPED_EARLY = {
    "train": lambda args: "before training started; nothing to save; run the same command again",
    "eval": lambda args: "before the first episode ended; nothing to report",
    "dataset": lambda args: f"after 0 of {args.episodes} episodes; no dataset was written",
    "sweep": lambda args: "before the trials started; nothing was trained",
}


def main(argv: list[str] | None = None) -> int:
    with interrupts.handling():                  # first: SIGINT/SIGTERM honoured from here on
        args = None
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
            if args.command is None:
                parser.print_help()
                return 0
            code = _run(args)
        except KeyboardInterrupt:
            if interrupts.arrived() is None:
                raise
            code = None
        signum = interrupts.arrived()
        if signum is not None and (code is None or code < 128):
            # a signal that stopped the command before it could say so, or that a library
            # swallowed (the command then ran on): it arrived all the same
            if args is None:                     # it came while the parser was being built
                with contextlib.suppress(BaseException), contextlib.redirect_stderr(io.StringIO()):
                    args = build_parser().parse_args(argv)
            what = _STOPPED_EARLY.get(getattr(args, "command", None))
            line = f"interrupted by {signal.Signals(signum).name}" + (f" {what(args)}" if what else "")
            print(f"arm6r{' ' + args.command if args and args.command else ''}: {line}", file=sys.stderr)
            return 128 + signum
        return code


def _run(args: argparse.Namespace) -> int | None:
    try:
        return int(args.func(args) or 0)
    except (ValueError, TypeError, OSError, ImportError, RuntimeError) as err:
        if interrupts.arrived() is not None:
            return None                          # what the signal broke (a worker it ended): the signal says it
        # one line, never a traceback, for what a user can fix (OSError: disk full, read-only, ...)
        message = " ".join(str(err).split()) or type(err).__name__
        print(f"arm6r {args.command}: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
