# The PA against the FEM hemisphere (examples/fem_hemisphere_2_tools.yaml) as configured
# there (identification, the twin set on the markers, A as the twin's quasi-static
# response), 20 noise seeds. What each part does: studies/fem_hemisphere_2_tools_ablations.yaml;
# the baselines: studies/fem_hemisphere_2_tools_baselines.yaml. Results in
# docs/comparison.md ("The quasi-static Jacobian (2026-12-16)").
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_hemisphere_2_tools.yaml --workers 2
base: ../examples/fem_hemisphere_2_tools.yaml
mode: grid
parameters:
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
overrides:
  controller.pinv_damping: 0.02  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
  identify.enabled: true  # the example's, as recorded (before the cell's defaults changed, 2026-12-18)
