# The issue's honest world (docs/comparison.md, "Against a plant of other physics"): a
# finite-element foam hemisphere (radius 6 cm, E = 5 kPa, nu = 0.3, 200 kg/m^3, ~1000
# nodes) under gravity on a table with friction, two tools holding ~1 cm patches of its dome,
# two feature points on the dome, a taught target, 0.4 mm noise. The controller's model is an
# MSM of 800 nodes with the thesis's sparse parameters and the same gravity and table.
# The controller is the cell's default, set by nothing here (docs/comparison.md, "The robustness
# zoo"): the twin set on the markers at every measurement, A the twin's quasi-static response
# with a damped pseudo-inverse (mu = 0.05) weighted by the energy each command stores in the
# twin (energy_weight 5), no feed-forward term, the gain rising to 6/s near the target while
# the features move as the A predicts, the model's parameters as written
# (identify.enabled would fit them from a 2.7 s excitation first).
# Converged: every point within 2 mm for 0.5 s, at 0.81 s (seed 1; 2.49 s with the constant
# gain of before, --set controller.gain_near=0). With the thesis's one-period A
# (controller.quasi_static: false) A is near singular here (smallest singular value 1e-5 to
# 3e-4, the MSM diffuses a tool's motion over the dome while the foam carries it across
# within a period), the commands saturate, the tools squeeze the dome and an element inverts.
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
controller: {type: pa}
sensor: {noise: uniform, amplitude: 0.0004}
run: {duration: 10, converge_threshold: 0.002, converge_hold: 0.5}
