# Published models: file -> env id and algorithm. Each loads the standard SB3 way,
# ALGO.load(path, env=gym.make(env_id)) (tests/test_ecosystem.py), and `arm6r eval` runs it.
sac_viapoint_dense.zip:
  env_id: Arm6RBallGraspViaPointDense-v0
  algo: sac
  trained_on: "the 50 ms setpoint physics (before the servo-rate pipeline); see README"
