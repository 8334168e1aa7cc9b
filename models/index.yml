# Published models: file -> env id and algorithm. Each loads the standard SB3 way,
# ALGO.load(path, env=gym.make(env_id)) (tests/test_ecosystem.py), and `arm6r eval` runs it.
# Each zip's data entry also records what it was trained on (env_id, robot, arm, space_options:
# arm6r_gym/agents/trained_on.py), written by scripts/migrate_model_spaces.py, its weights
# untouched; `arm6r eval` and `arm6r dataset` refuse it elsewhere unless --allow-env-mismatch.
# Both are final models of configs/sweeps/viapoint_demos300.yml (scripts/train_viapoint_reliable.sh
# picks, per reward, the seed with the best success on 100 unseen episodes, the lowest on a tie).
sac_viapoint_dense.zip:
  env_id: Arm6RBallGraspViaPointDense-v0
  algo: sac
  trained_on: "the servo-rate physics with clipped via-points and reopening fingers; seed 1 of configs/sweeps/viapoint_demos300.yml (300 planner episodes in the replay buffer), 20 min"
sac_her_viapoint.zip:
  env_id: Arm6RBallGraspViaPoint-v0
  algo: sac
  trained_on: "the same physics; seed 1 of configs/sweeps/viapoint_demos300.yml (sparse reward + HER, 300 planner episodes), 20 min"
