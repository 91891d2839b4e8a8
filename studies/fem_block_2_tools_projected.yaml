# The PA against the FEM block (examples/fem_block_2_tools.yaml), 20 noise seeds, with the
# twin's state set from the markers at every measurement (perception.projection: 1, the
# quasi-static projection and the force that holds it; docs/numerics.md) and the model
# identified from an excitation at the servo's 5 cm/s (the example's identify.speed), with
# and without the identification (as studies/fem_block_3_tools_projected.yaml).
# Compare with studies/fem_block_2_tools.yaml (the held force (4.7), excitation at 2 cm/s).
# Results in docs/comparison.md ("Against a plant of other physics").
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_block_2_tools_projected.yaml --workers 2
base: ../examples/fem_block_2_tools.yaml
mode: grid
parameters:
  identify.enabled: [true, false]
  perception.gain: [0]
  perception.projection: [1]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
overrides:
  controller.quasi_static: false  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  controller.pinv_damping: 0  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  identify.speed: 0.05  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
