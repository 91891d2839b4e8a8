# What each part of examples/fem_hemisphere_3_tools.yaml does, without the identification
# (which costs most of a run's time): A as the twin's quasi-static or one-period response
# (the thesis's (3.70)), with and without the twin set on the markers; 20 seeds.
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_hemisphere_3_tools_ablations.yaml --workers 2
base: ../examples/fem_hemisphere_3_tools.yaml
mode: grid
parameters:
  controller.quasi_static: [true, false]
  perception.projection: [1, 0]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
overrides:
  controller.pinv_damping: 0.02  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  identify.enabled: false
