# The mild preset with the ball's rolling friction the model's (docs/results.md#robustness-under-domain-randomization;
# the published 98% was measured with mild as it was before issue 34: latency 0-1, frictions x0.5-1.5, action noise in
# [-1, 1] units):
#   arm6r eval --env Arm6RBallInterceptViaSequence-v0 --policy planner --episodes 100 --seed 100000 \
#     --randomize configs/randomize/mild_fixed_rolling_friction.yml
preset: mild
ball_rolling_friction_scale: 1.0
