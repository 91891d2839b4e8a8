# KNOWN FAILURE (2026-12-16): the PA does not converge on this FEM hemisphere and the run
# ends as a plant fault (an inverted element) because the tools are driven into the object.
# The identification finds no better fit than its start (whose one-period prediction is
# already at the noise level, 0.6 mm), and with the twin set on the markers the one-period
# prediction error is 1.2-1.5 mm, yet A is near singular (smallest singular value 1e-5 to
# 3e-4): the commands saturate in every period and the tools squeeze the dome. 3 tools:
# each tool moved inward where the teaching moved it outward, the error stalls at 5 mm
# (with controller.pinv_damping: 0.05, unsaturated) and an element inverts at 5.3 s (1.45 s
# undamped); 2 tools: the error grows to 43 mm and an element inverts at 2.4 s. The fault
# itself is the plant doing its job (docs/comparison.md). Kept as the next case to fix.
# The issue's honest world (docs/comparison.md, "Against a plant of other physics"): a
# finite-element foam hemisphere (radius 6 cm, E = 5 kPa, nu = 0.3, 200 kg/m^3, ~1000
# nodes) under gravity on a table with friction, two tools holding ~1 cm patches of its dome, two feature
# points on the dome, a taught target, 0.4 mm noise. The controller's model is an
# MSM of 800 nodes with the thesis's sparse parameters and the same gravity and table, its stiffness and dampings
# identified from a 2.7 s excitation before servoing, the twin set on the
# markers (perception.projection), without b. Converged: every point within 2 mm for 0.5 s.
scenario: fem_hemisphere_2_tools
seed: 1
object: {shape: hemisphere, radius: 0.06}
plant:
  physics: fem
  nodes: 1000
  young: 5000
  poisson: 0.3
  density: 200
  rayleigh: [5, 0]
  gravity: [0, 0, -9.81]
  table: {height: 0, friction: 0.5}
model:
  nodes: 800
  mass: 3.5e-4
  stiffness: 13
  damping: 0.13
  gravity: [0, 0, -9.81]
  table: {height: 0, friction: 0.5}
tools:
  points: [[0.046, 0.0, 0.0386], [-0.046, 0.0, 0.0386]]
  max_speed: 0.05
  grasp_radius: 0.009
features:
  points: [[0.0, 0.0282, 0.053], [-0.0, -0.0282, 0.053]]
target:
  mode: teach
  motions: [{duration: 1.0, velocities: [[0.008, 0.003, 0.006], [-0.008, -0.003, 0.006]]}]
  settle: 2.0
identify: {enabled: true}
perception: {projection: 1}
controller: {type: pa, gain: 0.9, rho: 20, dt: 0.0015, feedforward: false}
sensor: {noise: uniform, amplitude: 0.0004}
run: {duration: 10, converge_threshold: 0.002, converge_hold: 0.5}
