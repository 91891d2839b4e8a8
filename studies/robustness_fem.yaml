# The robustness map of studies/robustness.yaml rerun against the FEM block
# (examples/fem_block_3_tools.yaml): the controller's model has the thesis's sparse
# stiffness and damping multiplied by the factors below, no identification, the twin set on
# the markers (perception.projection: 1). One seed (0.4 mm noise). Results in
# docs/comparison.md ("Against a plant of other physics").
#   OMP_NUM_THREADS=1 msmpy sweep studies/robustness_fem.yaml --workers 2
base: ../examples/fem_block_3_tools.yaml
mode: grid
parameters:
  model.stiffness_factor: [0.25, 0.5, 1, 2, 4, 6, 8]
  model.damping_factor: [0.1, 0.25, 0.5, 1, 2]
overrides:
  controller.quasi_static: false  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  controller.pinv_damping: 0  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  identify.enabled: false
  perception.gain: 0
  perception.projection: 1
  run.log_nodes_every: 0
