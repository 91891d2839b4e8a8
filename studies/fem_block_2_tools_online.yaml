# The PA against the FEM block (examples/fem_block_2_tools.yaml), 20 noise seeds, with the
# model's dynamics identified online during servoing (identify.online) instead of by the
# excitation before it (identify.enabled): the thesis's model at the start, refined from
# every period's measured motion. Results in docs/comparison.md ("Online identification").
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_block_2_tools_online.yaml --workers 2
base: ../examples/fem_block_2_tools.yaml
mode: grid
parameters:
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
overrides:
  controller.quasi_static: false  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  controller.pinv_damping: 0  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  identify.enabled: false
  identify.online: true
