# The mild preset with the ball's rolling friction the model's (docs/results.md#robustness-under-domain-randomization):
#   arm6r eval --env Arm6RBallInterceptViaSequence-v0 --policy planner --episodes 100 --seed 100000 \
#     --randomize configs/randomize/mild_fixed_rolling_friction.yml
preset: mild
ball_rolling_friction_scale: 1.0
