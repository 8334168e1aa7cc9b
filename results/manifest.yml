# Every figure and table the docs quote: where it is quoted, the script and the command that make
# it, and the files it is made from. results/README.md says what each folder is.
#
#   output      the figure or table: a file, or PAGE#anchor for a table written into a docs page
#   kind        figure | table
#   quoted_in   the pages that embed or name it
#   script      the repository script that runs `command` (null: no script; the command alone)
#   command     the command that writes `output`, run from the repository root; with
#               `stdout: true` the script writes the command's standard output to `output`
#   inputs      the kept files it is made from (glob patterns; [] where it measures afresh)
#   from_kept_files  true where `command` reads only `inputs` and writes `output` byte for byte:
#               tests/test_results_manifest.py runs it and compares (the tables only)
#   note        what a reader should know (optional)
#
# tests/test_results_manifest.py checks that every file named here exists (each glob matches),
# that every figure of docs/ and every results/ file a page embeds is an entry here, that each
# page named in quoted_in does quote it, and that each script names its output.

# ---------------------------------------------------------------- the source's comparison

- output: docs/joint3_cubic_vs_quintic.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/reproduce_results.sh
  command: arm6r plot trajectory --joint 3 --seed 0 --out docs/joint3_cubic_vs_quintic.png --force
  inputs: []

- output: docs/joint3_cubic_quintic_spline.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/reproduce_results.sh
  command: arm6r plot trajectory --joint 3 --seed 0 --spline --out docs/joint3_cubic_quintic_spline.png --force
  inputs: []

- output: results/compare_planners.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/reproduce_results.sh
  command: arm6r compare-planners --n 100 --seed 0 --no-progress --json results/compare_planners.json --force
  stdout: true
  inputs: []
  note: writes results/compare_planners.json (every figure of the table) beside it

# ---------------------------------------------------------------- pictures of the envs and the GUI

- output: docs/ball_grasp_quintic.gif
  kind: figure
  quoted_in: [README.md, docs/index.md, docs/environments/ball-grasp.md]
  script: scripts/reproduce_results.sh
  command: arm6r demo --interpolation quintic --seed 3 --out docs/ball_grasp_quintic.gif --force
  inputs: []

- output: docs/ball_place.gif
  kind: figure
  quoted_in: [docs/environments/ball-place.md]
  script: scripts/place_planner_check.sh
  command: arm6r eval --env Arm6RBallPlaceViaPoint-v0 --policy planner --episodes 1 --seed 3 --no-progress --video docs/ball_place.gif --force
  inputs: []

- output: docs/ball_over_wall.gif
  kind: figure
  quoted_in: [docs/environments/ball-over-wall.md]
  script: scripts/wall_check.py
  command: python scripts/wall_check.py
  inputs: []
  note: the script's last step; it records the episode `arm6r eval --env Arm6RBallOverWallViaPoint-v0 --policy planner --episodes 1 --seed 3 --video docs/ball_over_wall.gif` records (`--no-gif` skips it)

- output: docs/ball_intercept.gif
  kind: figure
  quoted_in: [docs/environments/ball-intercept.md]
  script: scripts/intercept_check.sh
  command: arm6r eval --env Arm6RBallInterceptViaPoint-v0 --policy planner --episodes 1 --seed 3 --no-progress --video docs/ball_intercept.gif --force
  inputs: []

- output: docs/gui.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/reproduce_results.sh
  command: xvfb-run -a -s "-screen 0 1280x800x24" arm6r gui --exit-after 6 --screenshot docs/gui.png
  inputs: []

- output: docs/gui_over_wall.png
  kind: figure
  quoted_in: [docs/environments/ball-over-wall.md]
  script: scripts/reproduce_results.sh
  command: xvfb-run -a -s "-screen 0 1280x800x24" arm6r gui --task OverWall --exit-after 8 --screenshot docs/gui_over_wall.png
  inputs: []

# ---------------------------------------------------------------- the reference planners

- output: docs/results.md#the-reference-policy-and-the-published-models
  kind: table
  quoted_in: [docs/results.md]
  script: null
  command: python scripts/results_table.py
  stdout: true
  from_kept_files: true
  inputs:
    - results/planner_ViaPoint_*.json
    - results/planner_ViaSequence_*.json
    - results/planner_EEDelta.json
    - results/planner_JointDelta.json
    - results/published_sac_viapoint_dense.json
    - results/published_sac_her_viapoint.json
    - results/published_sac_viapoint_dense_servo_rate.json
    - results/trained_sac_viapoint_dense.json
    - results/trained_sac_her_eedelta.json
    - results/trained_sac_her_jointdelta.json
  note: >-
    the table is written into the page; the evaluations behind it are written by
    scripts/reproduce_results.sh (planner_*, published_*) and scripts/train_baselines.sh
    (trained_*); published_sac_viapoint_dense_servo_rate.json is history (the first published
    model, since replaced) and no script rewrites it

- output: results/place/planner.md
  kind: table
  quoted_in: [docs/environments/ball-place.md]
  script: scripts/place_planner_check.sh
  command: scripts/place_planner_check.sh 500
  inputs: [results/place/planner_*.json]

- output: results/wall/planner.md
  kind: table
  quoted_in: [docs/environments/ball-over-wall.md]
  script: scripts/wall_check.py
  command: python scripts/wall_check.py --episodes 500 --seed 100000 --out results/wall
  inputs: [results/wall/planner_*.json, results/wall/direct_*.json]

- output: results/intercept/planner.md
  kind: table
  quoted_in: [docs/environments/ball-intercept.md]
  script: scripts/intercept_check.sh
  command: scripts/intercept_check.sh 500
  inputs: [results/intercept/planner_*.json, results/intercept/ignoring_*.json]

- output: results/ur5e/planner.md
  kind: table
  quoted_in: [docs/howto/ur5e.md]
  script: scripts/ur5e_check.py
  command: python scripts/ur5e_check.py --table
  stdout: true
  inputs: [results/ur5e/planner_*.json]
  from_kept_files: true
  note: the ids measured so far at 100 (or 500) unseen episodes from seed 300000 (results/ur5e/README.md);
    `python scripts/ur5e_check.py --episodes 500 --seed 300000` measures all 16 dense ids

- output: results/intercept/friction.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/intercept_friction.py
  command: python scripts/intercept_friction.py
  inputs: []

# ---------------------------------------------------------------- learning on the grasp

- output: results/sweeps/viapoint_demos300/table.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/train_viapoint_reliable.sh
  command: python scripts/results_table.py --sweep viapoint_demos300
  stdout: true
  from_kept_files: true
  inputs:
    - results/sweeps/viapoint_demos300/study.json
    - results/sweeps/viapoint_demos300/eval_unseen/*.json
    - results/sweeps/viapoint_demos300/runs/*/eval/evaluations.npz
    - results/sweeps/viapoint_demos300/runs/*/summary.json

- output: docs/viapoint_demos300.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/train_viapoint_reliable.sh
  command: arm6r plot curves --study results/sweeps/viapoint_demos300 --out docs/viapoint_demos300.png --force
  inputs: [results/sweeps/viapoint_demos300/runs/*/eval/evaluations.npz, results/sweeps/viapoint_demos300/runs/*/summary.json]

- output: results/sweeps/viapoint_reliable/table.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/train_viapoint_reliable.sh
  command: python scripts/results_table.py --sweep viapoint_reliable
  stdout: true
  from_kept_files: true
  inputs:
    - results/sweeps/viapoint_reliable/study.json
    - results/sweeps/viapoint_reliable/eval_unseen/*.json
    - results/sweeps/viapoint_reliable/runs/*/eval/evaluations.npz
    - results/sweeps/viapoint_reliable/runs/*/summary.json
  note: the script takes the sweep's name, `scripts/train_viapoint_reliable.sh viapoint_reliable`

- output: docs/viapoint_reliable.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/train_viapoint_reliable.sh
  command: arm6r plot curves --study results/sweeps/viapoint_reliable --out docs/viapoint_reliable.png --force
  inputs: [results/sweeps/viapoint_reliable/runs/*/eval/evaluations.npz]

- output: docs/learning_curves.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/train_baselines.sh
  command: >-
    arm6r plot curves --runs results/runs/sac_viapoint_dense results/runs/sac_viapoint_dense_nograspterm_stopped
    results/runs/sac_her_eedelta results/runs/sac_her_jointdelta --out docs/learning_curves.png --force
  inputs: [results/runs/*/eval/evaluations.npz, results/runs/*/progress.csv]

- output: docs/pilot_viapoint_dense.png
  kind: figure
  quoted_in: [docs/results.md]
  script: null
  command: arm6r plot curves --study results/sweeps/pilot_viapoint_dense --out docs/pilot_viapoint_dense.png --force
  inputs: [results/sweeps/pilot_viapoint_dense/runs/*/eval/evaluations.npz]
  note: >-
    no script draws it; the command redraws the same curves from the kept files (checked by
    hand: the kept PNG is an earlier version of the plot's styling, its lines are the same)

- output: results/sweeps/study/table.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/study.sh
  command: python scripts/results_table.py --study study
  stdout: true
  from_kept_files: true
  inputs:
    - results/sweeps/study/study.json
    - results/sweeps/study/eval_unseen/*.json
    - results/sweeps/study/runs/*/eval/evaluations.npz

- output: docs/study_curves.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/study.sh
  command: arm6r plot curves --study results/sweeps/study --out docs/study_curves.png --force
  inputs: [results/sweeps/study/runs/*/eval/evaluations.npz]
  note: "`scripts/study.sh --report` makes the table and this figure from the kept files"

# ---------------------------------------------------------------- learning the new tasks

- output: results/sweeps/tasks_viapoint_dense/table.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/tasks_study.sh
  command: python scripts/results_table.py --sweep tasks_viapoint_dense
  stdout: true
  from_kept_files: true
  inputs:
    - results/sweeps/tasks_viapoint_dense/study.json
    - results/sweeps/tasks_viapoint_dense/eval_unseen/*.json
    - results/sweeps/tasks_viapoint_dense/runs/*/eval/evaluations.npz
    - results/sweeps/tasks_viapoint_dense/runs/*/summary.json
  note: "`REPORT=1 scripts/tasks_study.sh` makes the table and the figure from the kept files"

- output: docs/tasks_viapoint_dense.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/tasks_study.sh
  command: arm6r plot curves --study results/sweeps/tasks_viapoint_dense --out docs/tasks_viapoint_dense.png --force
  inputs: [results/sweeps/tasks_viapoint_dense/runs/*/eval/evaluations.npz]

- output: results/sweeps/tasks_study/table.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/tasks_study.sh
  command: python scripts/results_table.py --sweep tasks_study
  stdout: true
  from_kept_files: true
  inputs:
    - results/sweeps/tasks_study/study.json
    - results/sweeps/tasks_study/eval_unseen/*.json
    - results/sweeps/tasks_study/runs/*/eval/evaluations.npz
    - results/sweeps/tasks_study/runs/*/summary.json
  note: "`REPORT=1 scripts/tasks_study.sh tasks_study`; the seed-3 runs of its decision budget come from scripts/tasks_study_seed3.sh"

- output: results/sweeps/tasks_study/table_configurations.md
  kind: table
  quoted_in: [docs/results.md]
  script: null
  command: python scripts/results_table.py --study tasks_study
  stdout: true
  from_kept_files: true
  inputs:
    - results/sweeps/tasks_study/study.json
    - results/sweeps/tasks_study/eval_unseen/*.json
  note: scripts/tasks_study.sh does not write this one; the command does (checked byte for byte by the test)

- output: docs/tasks_study.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/tasks_study.sh
  command: arm6r plot curves --study results/sweeps/tasks_study --out docs/tasks_study.png --force
  inputs: [results/sweeps/tasks_study/runs/*/eval/evaluations.npz]

# ---------------------------------------------------------------- robustness

- output: results/robustness/robustness.md
  kind: table
  quoted_in: [docs/results.md, docs/howto/randomization.md]
  script: scripts/reproduce_results.sh
  command: python -m arm6r_gym.apps.robustness --out results/robustness --episodes 500 --jobs 2 --figure docs/robustness.png
  inputs: [results/robustness/cells/*.json]
  note: resumable cell by cell; writes results/robustness/robustness.json beside it

- output: docs/robustness.png
  kind: figure
  quoted_in: [docs/results.md, docs/howto/randomization.md]
  script: scripts/reproduce_results.sh
  command: python -m arm6r_gym.apps.robustness --out results/robustness --episodes 500 --jobs 2 --figure docs/robustness.png
  inputs: [results/robustness/cells/*.json]
  note: a copy is kept as results/robustness/robustness.png

- output: results/robustness/planner_mild.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/reproduce_results.sh
  command: python -m arm6r_gym.apps.robustness --out results/robustness --planner-everywhere mild --episodes 100 --jobs 2
  inputs: [results/robustness/cells/planner_mild__*.json]
  note: writes results/robustness/planner_mild.json beside it

- output: results/robustness/planner_mild_issue34/README.md
  kind: table
  quoted_in: [docs/results.md]
  script: null
  command: "for id in ID...; do arm6r eval --env $id --policy planner --randomize mild --episodes 100 --seed 400000 --no-progress --json results/robustness/planner_mild_issue34/$id.json; done (the 16 sparse task x mode ids; the README's table is written from the JSONs)"
  inputs: [results/robustness/planner_mild_issue34/*.json]
  note: "issue 34's mild, 100 episodes per id; pending: the same at --episodes 500 into planner_mild_issue34/500/ (the README has the exact loop)"

# ---------------------------------------------------------------- speed

- output: results/bench.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/reproduce_results.sh
  command: arm6r bench --only all
  stdout: true
  inputs: []

- output: results/bench_tasks.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/reproduce_results.sh
  command: arm6r bench --only tasks
  stdout: true
  inputs: []

- output: results/bench_compare.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/reproduce_results.sh
  command: benchmarks/bench_compare.sh
  stdout: true
  inputs: []
  note: builds panda-gym's and Gymnasium-Robotics' virtual environment once (needs the package index)

- output: results/pipeline_levers.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/reproduce_results.sh
  command: python benchmarks/pipeline_levers.py
  stdout: true
  inputs: []

- output: results/fast_physics/table.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/fast_physics_check.sh
  command: scripts/fast_physics_check.sh 500
  stdout: true
  inputs: [results/fast_physics/planner_*.json, results/fast_physics/published_*.json]
  note: the script evaluates into results/fast_physics/*.json, then prints this table from them

- output: docs/results.md#training-speed-and-threads
  kind: table
  quoted_in: [docs/results.md]
  script: null
  command: python benchmarks/threads.py
  inputs: []
  note: the table was written by hand from the script's printed lines; no output file is kept

- output: results/bench_train.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/learner_study.sh
  command: arm6r bench --only train
  stdout: true
  inputs: []

- output: results/learner.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/learner_study.sh
  command: python scripts/results_table.py --learner
  stdout: true
  from_kept_files: true
  inputs:
    - results/sweeps/learner_sbx_viapoint/runs/*/eval/evaluations.npz
    - results/sweeps/learner_sbx_eedelta/runs/*/eval/evaluations.npz
    - results/sweeps/viapoint_demos300/runs/*/eval/evaluations.npz
    - results/sweeps/study/runs/*/eval/evaluations.npz
  note: "`REPORT=1 scripts/learner_study.sh` makes it from the kept files"

- output: docs/learner_eedelta.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/learner_study.sh
  command: >-
    arm6r plot curves --runs results/sweeps/study/runs/sac_Arm6RBallGraspEEDeltaDense-v0_s{1,2,3}
    results/sweeps/learner_sbx_eedelta/runs/sbx_sac_Arm6RBallGraspEEDeltaDense-v0_s{1,2,3} --out docs/learner_eedelta.png --force
  inputs:
    - results/sweeps/study/runs/sac_Arm6RBallGraspEEDeltaDense-v0_s*/eval/evaluations.npz
    - results/sweeps/learner_sbx_eedelta/runs/sbx_sac_Arm6RBallGraspEEDeltaDense-v0_s*/eval/evaluations.npz
  note: the script passes the runs seed by seed (SB3's s1, SBX's s1, SB3's s2, ...), which orders the legend

# ---------------------------------------------------------------- the learner issue

- output: results/learner_levers.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/learner_levers.py
  command: python scripts/learner_levers.py configs/levers/grasp.yml --report results/levers
  stdout: true
  inputs: [results/levers/*/*/summary.json, results/levers/*/*/eval/evaluations.npz, results/levers/*/*/unseen_*.json]
  from_kept_files: true
  note: trained by `python scripts/learner_levers.py configs/levers/grasp.yml --keep results/levers`, the unseen checks by `--unseen`

- output: results/fast_physics/tasks.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/physics_choice.sh
  command: scripts/physics_choice.sh 500
  inputs: [results/fast_physics/grasp/*.json, results/fast_physics/place/*.json, results/fast_physics/wall/*.json, results/fast_physics/intercept/*.json]
  note: resumable; the evaluations it finds kept are not run again, and it writes this table from them

- output: results/sweeps/tasks_study/field.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/field_report.sh
  command: python -m arm6r_gym.agents.field_report results/sweeps/tasks_study --out results/sweeps/tasks_study/field
  stdout: true
  inputs: [results/sweeps/tasks_study/eval_unseen/*_model.json]
  note: the bootstrap is seeded, so the table regenerates byte for byte (20,000 resamples, about 30 s of a core; not rerun by the test); writes field.json and the profiles field.png beside it

- output: results/sweeps/tasks_study/field.png
  kind: figure
  quoted_in: [docs/results.md]
  script: scripts/field_report.sh
  command: python -m arm6r_gym.agents.field_report results/sweeps/tasks_study --out results/sweeps/tasks_study/field
  inputs: [results/sweeps/tasks_study/eval_unseen/*_model.json]

- output: results/bench_train_modes.md
  kind: table
  quoted_in: [docs/results.md]
  script: scripts/learner_levers.py
  command: python scripts/learner_levers.py configs/levers/grasp.yml --bench
  stdout: true
  inputs: []
  note: arm6r bench's learner rows for the four dense grasp ids (today's SAC, SBX 128x128, the winner), one core
