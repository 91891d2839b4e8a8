# In the thesis's own conditions (no gravity, no table, an MSM plant).
# Figs. 5.4-5.9's feature on the simulated hemisphere: the 3D spherical Fourier descriptors
# (5.4) with p = 1, q = 3 (dim 24) of all its surface points, M = 3 tools (9 DOF: under-
# actuated); the desired surface taught by moving the tools and letting the object settle.
# The thesis's figures are two-arm experiments: fig5_4_hemisphere_spherical_fourier_2_tools.yaml
# and fig5_7_hemisphere_spherical_fourier_2_tools_large.yaml. Converged when
# |s - s*| is under 5 % of its first value (held 0.5 s); A_s from the quasi-static A.
# The controller as recorded for this figure (the twin's quasi-static A every period, its first order within a 10 % residual, mu = 0.01, with b, the
# twin open loop), set here: the cell's defaults are the robustness zoo's (docs/comparison.md).
scenario: fig5_4_hemisphere_spherical_fourier_3_tools
object: {shape: hemisphere, radius: 0.06}
plant: {nodes: 400, mass: 3.5e-4, stiffness: 13, damping: 0.13, dt: 0.0015}
model: {nodes: 400, mass: 3.5e-4, stiffness: 13, damping: 0.13}
controller: {type: pa, gain: 0.9, gain_near: 0, rho: 20, quasi_static: true, quasi_static_refresh: 1, quasi_static_tolerance: 0.1, pinv_damping: 0.01, feedforward: true}
perception: {projection: 0}
sensor: {noise: none}
tools: {points: [[0.046, 0.0, 0.0386], [-0.023, 0.0398, 0.0386], [-0.023, -0.0398, 0.0386]], max_speed: 0.05}
features: {type: spherical_fourier, select: surface, harmonics: 1, harmonics_phi: 3}
target:
  mode: teach
  motions: [{duration: 1.0, velocities: [[0.012, 0.0, 0.004], [-0.004, 0.006, -0.006], [-0.004, -0.006, 0.008]]}]
  settle: 3.0
run: {duration: 10, converge_fraction: 0.05, converge_hold: 0.5}
