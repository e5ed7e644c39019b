# Aggregate rotation, constant gravity force: the "const" case of the paper's Fig. 13 (Appendix A). The same
# scene as aggregate_rotation.yaml (standard scene at a = 140 000 km with friction k_f = 0.1) but with self-gravity
# held constant over each interval dT = 0.005 orbits (gravity.expansion = constant), the paper's earlier method.
# Eq. (A.7): for a rigid aggregate this feeds energy at a rate proportional to dT into its libration about the
# radial alignment, so the oscillation of <omega_z>/Omega about 1 grows (roughly exponentially, the time scale
# ~ 1/dT) until the aggregate tumbles chaotically, leaks particles and may settle in retrograde rotation.
# --set gravity.dt_orbits=0.001 gives the paper's other "const" curve (instability about 5 times later).
# Checks in tests/test_hard_aggregates.py (growth rate against eq. (A.7) by default; this scene with --long).
# Run: ringsim run --scene config/scenes/aggregate_rotation_constant.yaml --orbits 100 -o aggregate_rotation_constant.nc
a_km: 140000.0
friction:
  law: coulomb
  k_f: 0.1
gravity:
  expansion: constant
  dt_orbits: 0.005
