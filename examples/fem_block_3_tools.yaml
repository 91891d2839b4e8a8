# The default cell (examples/default.yaml links here; the main job of scripts/demo.sh) and the
# issue's honest world (docs/comparison.md, "Against a plant of other physics"): a
# finite-element foam block (E = 5 kPa, nu = 0.3, 200 kg/m^3, 1542 nodes) under gravity on a
# table with friction, three tools holding ~1 cm patches of its top face, three feature
# points on the top face, a taught target, 0.4 mm noise. The controller's model is the
# thesis's sparse MSM with the same gravity and table.
# The controller is the cell's default, set by nothing here (docs/comparison.md, "The robustness
# zoo"): the twin set on the markers at every measurement, A the twin's quasi-static response
# with a damped pseudo-inverse (mu = 0.05) weighted by the energy each command stores in the
# twin (energy_weight 5), no feed-forward term, the gain rising to 6/s near the target while
# the features move as the A predicts, the model's parameters as written
# (identify.enabled would fit them from a 2.7 s excitation first).
# Converged: every point within 2 mm for 0.5 s; seed 1 at 0.69 s (1.62 s with the constant
# gain of before, --set controller.gain_near=0). With the thesis's law
# (--set controller.feedforward=true --set controller.quasi_static=false --set
# controller.pinv_damping=0 --set perception.projection=0 --set controller.gain_near=0) every one of the 333 periods
# saturates and the error never holds under 2 mm for 0.5 s.
scenario: fem_block_3_tools
seed: 1
object: {shape: block, size: [0.125, 0.125, 0.0625]}
plant:
  physics: fem
  nodes: 1542
  young: 5000
  poisson: 0.3
  density: 200
  rayleigh: [5, 0]
  gravity: [0, 0, -9.81]
  table: {height: 0, friction: 0.5}
model:
  nodes: 1542
  mass: 3.5e-4
  stiffness: 13
  damping: 0.13
  gravity: [0, 0, -9.81]
  table: {height: 0, friction: 0.5}
tools:
  points: [[0.03, 0.03, 0.0625], [0.095, 0.03, 0.0625], [0.0625, 0.095, 0.0625]]
  max_speed: 0.05
  grasp_radius: 0.009
features:
  points: [[0.04, 0.055, 0.0625], [0.085, 0.055, 0.0625], [0.0625, 0.075, 0.0625]]
target:
  mode: teach
  motions: [{duration: 1.0, velocities: [[-0.006, -0.004, 0.008], [0.006, -0.004, 0.008], [0.0, 0.007, 0.008]]}]
  settle: 2.0
controller: {type: pa}
sensor: {noise: uniform, amplitude: 0.0004}
run: {duration: 10, converge_threshold: 0.002, converge_hold: 0.5}
