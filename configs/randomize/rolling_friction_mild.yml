# The mild preset's rolling-friction factor alone as it was before issue 34 (x0.5-1.5; mild is
# x0.75-1.25 since), the range of the published row (docs/results.md#robustness-under-domain-randomization):
#   arm6r eval --env Arm6RBallInterceptViaSequence-v0 --policy planner --episodes 200 --seed 100000 \
#     --randomize configs/randomize/rolling_friction_mild.yml
ball_rolling_friction_scale: [0.5, 1.5]
