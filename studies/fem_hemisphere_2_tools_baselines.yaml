# Broyden (Navarro-Alarcon et al. 2013) and the nearest-tool P law against the FEM
# hemisphere (examples/fem_hemisphere_2_tools.yaml), 20 seeds (6 until 2026-12-16), those of
# studies/fem_hemisphere_2_tools.yaml. Results in docs/comparison.md.
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_hemisphere_2_tools_baselines.yaml --workers 2
base: ../examples/fem_hemisphere_2_tools.yaml
mode: grid
parameters:
  controller.type: [broyden, nearest_p]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
overrides:
  identify.enabled: false
  perception.projection: 0
