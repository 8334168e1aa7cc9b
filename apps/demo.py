"""Headless video of the reference policy's ball grasp with the planned path drawn over it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from arm6r_gym.apps.experiments import scenario_from_seed
from arm6r_gym.sim import project
from arm6r_gym.trajectory import plan

__all__ = ["make_demo"]


def make_demo(out: str | Path, interpolation: str = "quintic", seed: int = 0, width: int = 360,
              height: int = 270, fps: int = 20) -> dict:
    """Record the ViaSequence reference grasp (start → via-point 1 → via-point 2 → ball, then
    grasp and lift) as a GIF or MP4, the planned hand path and via-points drawn on every frame.
    Returns a summary (frames, success, path)."""
    import imageio.v2 as imageio
    from PIL import Image, ImageDraw

    from arm6r_gym.agents import PlannerPolicy
    from arm6r_gym.envs.make import make_env

    out = Path(out)
    if out.suffix.lower() not in (".gif", ".mp4"):
        raise ValueError(f"--out must end in .gif or .mp4, got {out.name}")
    env = make_env("Arm6RBallGraspViaSequence-v0", interpolation=interpolation)
    base = env.unwrapped
    sim = base.sim
    sc = scenario_from_seed(seed, base.arm)
    traj = plan(sc.q_via, sc.times, method=interpolation, dt=0.01)
    path = base.arm.fk(traj.q)[:, :3, 3]
    vias = base.arm.fk(sc.q_via)[:, :3, 3]
    view, proj = sim.camera.matrices(width, height, target=(0.4, 0.0, 0.15), distance=1.0, yaw=35, pitch=-30)
    path_px = project(path, view, proj, width, height)
    via_px = project(vias, view, proj, width, height)
    frames = []

    def grab():
        img = Image.fromarray(sim.render(width, height, target=(0.4, 0.0, 0.15), distance=1.0, yaw=35, pitch=-30))
        draw = ImageDraw.Draw(img)
        draw.line([tuple(p) for p in path_px], fill=(30, 90, 230), width=2)
        for k, (x, y) in enumerate(via_px):
            r = 4
            colour = (255, 200, 0) if k else (120, 220, 120)
            draw.ellipse([x - r, y - r, x + r, y + r], outline=(20, 20, 20), fill=colour)
        draw.text((6, 4), f"{interpolation}  t = {sim.time:4.2f} s", fill=(0, 0, 0))
        frames.append(np.asarray(img))

    obs, _ = env.reset(seed=seed)
    grab()
    action, _ = PlannerPolicy(env).predict(obs)
    with base.every_control_period(grab):           # a frame every control period of the motion
        _, _, _, _, info = env.step(action)
    for _ in range(5):
        grab()
    env.close()
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix.lower() == ".gif":
        imageio.mimsave(out, frames[::2], duration=2.0 / fps, loop=0)
    else:
        imageio.mimsave(out, frames, fps=fps, macro_block_size=2)
    return {"frames": len(frames), "success": bool(info["is_success"]), "path": str(out)}
