# Broyden's model-free estimator on the same FEM block as studies/fem_block.yaml.
#   OMP_NUM_THREADS=1 msmpy sweep studies/fem_block_broyden.yaml --workers 2   (6 runs)
base: ../examples/fem_block_on_table.yaml
mode: grid
parameters:
  controller.type: [broyden]
  seed: [1, 2, 3, 4, 5, 6]
