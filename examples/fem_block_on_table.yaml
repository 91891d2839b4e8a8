# The thesis's default scenario's block (12.5 x 12.5 x 6.25 cm, three tools and three feature points
# on the top face) against a plant of other physics: a finite-element foam block (E = 5 kPa,
# nu = 0.3, 200 kg/m^3, 1542 nodes) resting under gravity on a table with friction, each
# tool holding a ~1 cm patch; the controller's MSM is the thesis's sparse model with the
# same gravity and table. 0.4 mm sensor noise; the thesis's arbitrary (offset) target.
# The controller is the cell's default, set by nothing here (docs/comparison.md, "The robustness
# zoo"): the twin set on the markers at every measurement, A the twin's quasi-static response
# with a damped pseudo-inverse (mu = 0.05) weighted by the energy each command stores in the
# twin (energy_weight 5), no feed-forward term, the gain rising to 6/s near the target while
# the features move as the A predicts, the model's parameters as written
# (identify.enabled would fit them from a 2.7 s excitation first).
# Seed 1 converges at 0.87 s (2.22 s with the constant gain of before, gain_near 0); with the thesis's law (--set controller.feedforward=true --set
# controller.quasi_static=false --set controller.pinv_damping=0 --set perception.projection=0 --set controller.gain_near=0)
# it saturates 190 of 333 periods and ends 2.8 mm off.
scenario: fem_block_on_table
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
  points: [[0.04, 0.045, 0.0625], [0.085, 0.045, 0.0625], [0.0625, 0.08, 0.0625]]
target:
  mode: offset
  offsets: [[-0.005, 0.0, 0.008], [0.005, 0.0, 0.008], [0.0, 0.005, 0.008]]
controller: {type: pa}
sensor: {noise: uniform, amplitude: 0.0004}
run: {duration: 10, converge_threshold: 0.002, converge_hold: 0.5}
