# Mass ratio 1000: the paper's size-distribution case (section 3): radii from the power law dN/dr ~ r^-3 of
# eq. (22) on 0.5-5 m (mass ratio 1000 between the extremes), otherwise the standard scene (N = 500,
# tau = 0.25, a = 130 000 km, Bridges et al. restitution, omega0/Omega = 400, linear gravity expansion).
# Its box is L ~ 84-89 m and D_clump ~ 24-26 m for seeds 0-2, so eq. (11), D_clump < R_grav <
# min(L/2, L - D_clump), holds for R_grav = 35 m (check: Scene.from_dict(...).derived raises otherwise; a
# different N or tau needs a new R_grav). The overlap of a small particle on a large one is the test here:
# it scales with the impact speed over omega0, not with the radius, so it is largest relative to r = 0.5 m.
# Checks in tests/test_hard_contacts.py (resting small-on-large contact, impacts, a short run of this scene).
# Run: ringsim run --scene config/scenes/mass_ratio_1000.yaml --orbits 10 -o mass_ratio_1000.nc
sizes:
  law: power_law
  r_min: 0.5
  r_max: 5.0
  q: 3.0
gravity:
  r_grav: 35.0
