# Aggregate rotation, linear gravity expansion: the case of the paper's Fig. 13 (Appendix A), the standard scene
# (Scene.standard(): N = 500 identical 1 m particles, rho = 900 kg/m^3, tau = 0.25, Bridges et al. restitution,
# omega0/Omega = 400, R_grav = 30 m, gravity refreshed every dT = 0.001 orbits with the linear expansion of
# eq. (21)) at a = 140 000 km, with surface friction k_f = 0.1. Practically all particles collect into one
# aggregate within the first tens of orbits; with friction its spin is the members' mean spin_z/Omega, and with
# the linear expansion it stays synchronous (1). Fig. 13 shows the linear expansion at dT = 0.005 and 0.0025:
# add --set gravity.dt_orbits=0.005 (or 0.0025). Compare aggregate_rotation_constant.yaml (the old constant
# force, whose aggregate librates with a growing amplitude until it tumbles).
# Checks in tests/test_hard_aggregates.py (short pre-assembled aggregates by default; this scene with --long).
# Run: ringsim run --scene config/scenes/aggregate_rotation.yaml --orbits 100 -o aggregate_rotation.nc
a_km: 140000.0
friction:
  law: coulomb
  k_f: 0.1
gravity:
  expansion: linear
