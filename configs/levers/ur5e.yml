# SAC on the UR5e (issue 36: "SAC on ViaPoint dense learns the grasp on the UR5e to >= 90% on 3
# seeds at the learner issue's budget"): the grasp's winning learner (configs/levers/grasp.yml,
# lever sbx128_utd4: SBX's SAC 128x128, 4 gradient steps per decision, the planner's 300
# demonstration episodes, here planned on the UR5e) at the same budget and evaluation schedule,
# with the env made on the UR5e preset. One run at a time:
#   nice -n 10 python scripts/learner_levers.py configs/levers/ur5e.yml --workers 1 --runs runs/levers --keep results/levers
#   python scripts/learner_levers.py configs/levers/ur5e.yml --runs runs/levers --keep results/levers --unseen
#   python scripts/learner_levers.py configs/levers/ur5e.yml --report results/levers
# The lever's name carries the robot, so its runs sit beside the source arm's in
# runs/levers/GraspViaPointDense/ and results/levers/GraspViaPointDense/ without mixing.
groups:
  - env: Arm6RBallGraspViaPointDense-v0
    seeds: [1, 2, 3]
    timesteps: 8000
    checkpoint_freq: 1000       # a model at every evaluation: the crossing is confirmed on unseen episodes
    hp: {eval_freq: 1000, eval_episodes: 30}
    levers:
      ur5e_sbx128_utd4: {algo: sbx_sac, hp: {policy_kwargs: {net_arch: [128, 128]}, gradient_steps: 4,
                                             env_kwargs: {robot: ur5e}}}
