# What the twin correction does on examples/fem_block_2_tools.yaml: the identified model
# (excitation at the servo's 5 cm/s) with the twin running open loop beside the object
# (perception.projection: 0 and no held force; a held force (4.7) at the example's gain
# of 1 N/m is refused, its stability bound 2 D / T falls to 0.43 N/m with the identified
# D). Compare with studies/fem_block_2_tools_projected.yaml (the twin set on the markers).
# Results in docs/comparison.md ("Against a plant of other physics"); about 7 min of CPU
# a run here (the identification).
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_block_2_tools_ablations.yaml --workers 2
base: ../examples/fem_block_2_tools.yaml
mode: grid
parameters:
  perception.projection: [0]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
overrides:
  controller.quasi_static: false  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  controller.pinv_damping: 0  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  identify.speed: 0.05  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  identify.enabled: true
  perception.gain: 0
