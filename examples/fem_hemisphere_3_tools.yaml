# KNOWN FAILURE (2026-12-15): on this TetGen hemisphere the FEM plant stops with an inverted
# element within seconds of servoing (2 tools: 0.18 s at 5 cm/s, 2.4 s at 2 cm/s; the
# elements are not slivers, quality 0.37 and 0.81; with a 15 mm grasp it happens at 0.92 s
# with no edge stretched beyond 1.19x, and with the tools still it does not happen: the
# cause is not found yet), and the identification finds no better fit than its start.
# Kept as the next case to fix.
# The issue's honest world (docs/comparison.md, "Against a plant of other physics"): a
# finite-element foam hemisphere (radius 6 cm, E = 5 kPa, nu = 0.3, 200 kg/m^3, ~1000
# nodes) under gravity on a table with friction, three tools holding ~1 cm patches of its dome, three feature
# points on the dome, a taught target, 0.4 mm noise. The controller's model is an
# MSM of 800 nodes with the thesis's sparse parameters and the same gravity and table, its stiffness and dampings
# identified from a 2.7 s excitation before servoing, the twin kept on the markers by
# (4.7). Converged: every point within 2 mm for 0.5 s.
scenario: fem_hemisphere_3_tools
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
  points: [[0.046, 0.0, 0.0386], [-0.023, 0.0398, 0.0386], [-0.023, -0.0398, 0.0386]]
  max_speed: 0.05
  grasp_radius: 0.009
features:
  points: [[0.0141, 0.0244, 0.053], [-0.0282, 0.0, 0.053], [0.0141, -0.0244, 0.053]]
target:
  mode: teach
  motions: [{duration: 1.0, velocities: [[0.008, 0.0, 0.006], [-0.004, 0.007, 0.006], [-0.004, -0.007, 0.006]]}]
  settle: 2.0
identify: {enabled: true}
perception: {gain: 1}
controller: {type: pa, gain: 0.9, rho: 20, dt: 0.0015}
sensor: {noise: uniform, amplitude: 0.0004}
run: {duration: 10, converge_threshold: 0.002, converge_hold: 0.5}
