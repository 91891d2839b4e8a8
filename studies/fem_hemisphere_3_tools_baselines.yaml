# Broyden (Navarro-Alarcon et al. 2013) and the nearest-tool P law against the FEM
# hemisphere (examples/fem_hemisphere_3_tools.yaml), seeds 1-6 of
# studies/fem_hemisphere_3_tools.yaml. Results in docs/comparison.md.
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_hemisphere_3_tools_baselines.yaml --workers 2
base: ../examples/fem_hemisphere_3_tools.yaml
mode: grid
parameters:
  controller.type: [broyden, nearest_p]
  seed: [1, 2, 3, 4, 5, 6]
overrides:
  identify.enabled: false
  perception.projection: 0
