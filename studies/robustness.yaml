# The thesis's robustness findings (Figs. 3.9 and 4.15) as a map: the controller's model
# stiffness from x0.25 to x8 and damping from x0.25 to x4 against the true (dense) plant.
#   msmpy sweep studies/robustness.yaml        (35 runs, a few minutes on 2 cores)
base: ../examples/fig3_8_dense_plant_sparse_model.yaml
mode: grid
parameters:
  model.stiffness_factor: [0.25, 0.5, 1, 2, 4, 6, 8]
  model.damping_factor: [0.25, 0.5, 1, 2, 4]
overrides:
  run.duration: 15
  run.log_nodes_every: 0
