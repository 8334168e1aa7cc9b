# Issue 37 (the intercept's spread on seeds nobody tuned on) and the learner issue's goal 2 on
# the intercept: `python scripts/learner_levers.py configs/levers/intercept.yml --workers 2
# --keep results/levers`. Seeds 4-13 (1-3 were the ones the shipped configuration was chosen
# on); the budget is issue 37's, 40,000 decisions, the mean seeds 1-3 made in their 30 minutes.
# The evaluations (30 episodes every 1,000 decisions, a model at each so a crossing is
# confirmed on unseen episodes) do not change the learning: they run on their own env and
# read the policy's deterministic action.
groups:
  - env: Arm6RBallInterceptViaPointDense-v0
    seeds: [4, 5, 6, 7, 8, 9, 10, 11, 12, 13]
    timesteps: 40000
    checkpoint_freq: 1000
    hp: {eval_freq: 1000, eval_episodes: 30}
    levers:
      # the default command: arm6r train --env Arm6RBallInterceptViaPointDense-v0 --algo sac --seed S
      today:          {algo: sac}
      # the grasp's winner (results/learner_levers.md): SBX's SAC 128x128 at 4 gradient steps
      # per decision, on three of the same seeds
      sbx128_utd4:    {algo: sbx_sac, seeds: [4, 5, 6], hp: {policy_kwargs: {net_arch: [128, 128]}, gradient_steps: 4}}
