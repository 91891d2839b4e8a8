# The PA against the FEM block (examples/fem_block_3_tools.yaml), 20 noise seeds: with and
# without the identification of the model's dynamics, with and without the twin kept on
# the markers (4.7), without the feed-forward b (the example says why). Baselines: studies/fem_block_3_tools_baselines.yaml. Results in
# docs/comparison.md ("Against a plant of other physics").
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_block_3_tools.yaml --workers 2
base: ../examples/fem_block_3_tools.yaml
mode: grid
parameters:
  identify.enabled: [true, false]
  perception.gain: [1, 0]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
overrides:
  controller.quasi_static: false  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  controller.pinv_damping: 0  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  perception.projection: 0  # as recorded on 2026-12-15, before the example set the twin on the markers
