# The PA against a plant of other physics (examples/fem_block_on_table.yaml: an FEM foam
# block under gravity on a table, the thesis's sparse MSM as the model, 0.4 mm noise):
# the thesis's law, the damped pseudo-inverse with a four-period prediction, and the twin
# kept on the markers by (4.7), six noise seeds each. Results: docs/comparison.md.
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_block.yaml --workers 2   (48 runs, ~6 min)
base: ../examples/fem_block_on_table.yaml
mode: grid
parameters:
  controller.pinv_damping: [0, 0.01]
  controller.prediction_periods: [1, 4]
  perception.gain: [0, 5]
  seed: [1, 2, 3, 4, 5, 6]
