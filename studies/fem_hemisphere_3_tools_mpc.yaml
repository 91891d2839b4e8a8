# The receding-horizon controller beside the PA on the FEM cell examples/fem_hemisphere_3_tools.yaml, both
# as the cell's defaults leave them (the twin set on the markers, the quasi-static A / prediction,
# the energy weight), 10 seeds; docs/comparison.md, "The quasi-static prediction".
#   msmpy sweep studies/fem_hemisphere_3_tools_mpc.yaml --workers 2
base: ../examples/fem_hemisphere_3_tools.yaml
mode: grid
parameters:
  controller.type: [pa, mpc]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
