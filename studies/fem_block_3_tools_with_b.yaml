# The thesis's full law (with the feed-forward -A^+ b) against the FEM block, with the
# identified model and the twin correction, 20 seeds: what b does when the twin is off the
# object (docs/comparison.md).
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_block_3_tools_with_b.yaml --workers 2
base: ../examples/fem_block_3_tools.yaml
mode: grid
parameters:
  identify.enabled: [true]
  perception.gain: [1]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
overrides:
  controller.quasi_static: false  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  controller.pinv_damping: 0  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  controller.feedforward: true
  perception.projection: 0  # as recorded on 2026-12-15
