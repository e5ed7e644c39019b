# The quick survey (the default of `snakemake`): every experiment of the paper at reduced fidelity,
# sized to run with its report in well under an hour on a 2-core laptop. Its numbers show the pipeline and
# the trends, not the paper's precision: the accretion distances rest on 2 seeds at 3 distances 10 000 km apart.
# The full survey: config/paper.yaml.
survey: quick
label: quick survey
reduced: >-
  2 seeds instead of 20; N = 200 (R_grav = 20 m) instead of 500; omega0/Omega = 100 instead of 400 (softer
  springs: overlaps up to 0.45 of r_i + r_j allowed); 8 orbits (2 discarded) instead of 50 (10); distances
  130 000, 140 000, 150 000 km instead of every 1000 km; fewer values per experiment; snapshots at N = 1000
  instead of 5000; aggregate and gravity-method runs of 16 orbits instead of 100
seeds: 2
scene:
  n_particles: 200
  gravity.r_grav: 20.0           # eq. (11) for N = 200: D_clump = 13.9 m < R_grav < L/2 = 25.1 m
  impacts.omega0_over_omega: 100  # Table 1: omega0/Omega = 100 moves the accretion distances ~2000 km outward
run:
  orbits: 8
  discard: 2
  max_overlap: 0.45              # impacts overlap ~ v/omega0: the fastest wake impacts reach ~0.2-0.3 at 100
a_km: [130000, 140000, 150000]
bootstrap: {samples: 1000, confidence: 0.68, seed: 1}
steady_state: {a_km: 130000}
bench:
  orbits: 0.1
  repeats: 3
  accuracy:                      # the study's quick size: ~1-2 minutes of one core
    size: quick
    orbits: 0.05
    repeats: 3
    samples: 10
    speeds: [0.0002, 0.001, 0.005]
    energy_orbits: 2.0
    aggregate_orbits: 1.5
snapshot_figures: {seed: 1}

experiments:
  standard:
    description: the standard case; detection methods 1-3 compared (Fig. 3) and the Renyi grid and exponent (Fig. 4)
  omega0:
    description: spring constant of the impact model
    dim: omega0_over_omega
    parameter: impacts.omega0_over_omega
    values: [100, 200]
  gravity_dt:
    description: interval of the gravity updates, linear expansion (eq. 21)
    dim: dt_orbits
    parameter: gravity.dt_orbits
    values: [0.001, 0.005]
  particles:
    description: number of particles at fixed tau (L grows as sqrt(N)); R_grav scaled with N (eq. 11)
    dim: n_particles
    values:
      - {label: "100", set: {n_particles: 100, gravity.r_grav: 15.0}, q_H: 5.0}
      - {label: "200", set: {n_particles: 200, gravity.r_grav: 20.0}, q_H: 5.0}
  restitution:
    description: constant coefficients of restitution against the Bridges et al. law
    dim: eps_n
    values:
      - {label: "0.1", set: {impacts.restitution: constant, impacts.eps_n: 0.1}}
      - {label: "0.5", set: {impacts.restitution: constant, impacts.eps_n: 0.5}}
      - {label: bridges, set: {impacts.restitution: bridges}}
  friction:
    description: surface friction with particle spins
    dim: k_f
    values:
      - {label: "0", set: {friction.law: none}}
      - {label: "0.1", set: {friction.law: coulomb, friction.k_f: 0.1}}
  sizes:
    description: >-
      identical 1 m particles against the power law dN/dr ~ r^-3 on 0.5-5 m (eq. 22), both at omega0/Omega = 200:
      at 100 the fastest impacts of 0.5 m particles would overlap more than half their radii
    dim: sizes
    set: {impacts.omega0_over_omega: 200}
    values:
      - {label: identical, set: {}}
      - label: power_law
        set: {sizes.law: power_law, sizes.r_min: 0.5, sizes.r_max: 5.0, sizes.q: 3.0, gravity.r_grav: 24.0}
  optical_depth:
    description: dynamical optical depth; tau = 0.1 runs 1.5 times as long; q_H scaled with tau as in the paper
    dim: tau
    values:
      - {label: "0.1", set: {tau: 0.1}, q_H: 3.5, run: {orbits: 12, discard: 3}}
      - {label: "0.25", set: {tau: 0.25}, q_H: 5.0}
      - {label: "0.5", set: {tau: 0.5, gravity.r_grav: 16.0}, q_H: 8.0}
  density:
    description: >-
      rho = 450 kg m^-3 with r = 2 m (L and R_grav scaled) against rho = 900, r = 1 m, compared at equal r_p
      (Fig. 6); the rho = 450 series sits 2^(1/3) times farther out (eq. 28)
    dim: rho_eps
    values:
      - {label: "900_bridges", set: {}}
      - label: "450_bridges"
        set: {density: 450.0, sizes.radius: 2.0, gravity.r_grav: 40.0}
        a_km: [164000, 176000, 189000]
      - {label: "900_0.5", set: {impacts.restitution: constant, impacts.eps_n: 0.5}}
      - label: "450_0.5"
        set: {density: 450.0, sizes.radius: 2.0, gravity.r_grav: 40.0, impacts.restitution: constant, impacts.eps_n: 0.5}
        a_km: [164000, 176000, 189000]
  aggregates:
    description: aggregates with friction k_f = 0.1; spin and shape against r_p (Fig. 12)
    set: {friction.law: coulomb, friction.k_f: 0.1}
    run: {orbits: 16}
    a_km: [150000, 180000]
    seeds: 1
  gravity_method:
    description: constant against linear gravity expansion (Appendix A) at 140 000 km with k_f = 0.1 (Fig. 13)
    dim: method
    values:
      - {label: constant_0.001, set: {gravity.expansion: constant, gravity.dt_orbits: 0.001}}
      - {label: constant_0.005, set: {gravity.expansion: constant, gravity.dt_orbits: 0.005}}
      - {label: linear_0.005, set: {gravity.expansion: linear, gravity.dt_orbits: 0.005}}
    set: {friction.law: coulomb, friction.k_f: 0.1}
    run: {orbits: 16}
    a_km: [140000]
    seeds: 1
  # The numerical knobs of the accuracy-versus-cost study that no experiment above varies, each value's accretion
  # outcome against the knob's most accurate value (the report's accuracy section)
  steps_per_impact:
    description: RK4 steps per impact duration pi/omega0 (the contact time step)
    dim: steps_per_impact
    parameter: steps_per_impact
    values: [50, 100]
  stepping:
    description: fast mode (free particles in one exact step per gravity interval) against paper mode
    dim: stepping
    parameter: stepping
    values: [fast, paper]
  integrator:
    description: >-
      contact integrator: RK4 split at damped contact onsets, whole steps with the onsets caught up at their end,
      plain RK4
    dim: integrator
    parameter: integrator
    values: [rk4_split, rk4_onset, rk4]
  gravity_expansion:
    description: linear against constant gravity force during each gravity interval (eq. 21)
    dim: expansion
    parameter: gravity.expansion
    values: [linear, constant]
  gravity_precision:
    description: gravity's pair terms in double or in single precision (mixed)
    dim: precision
    parameter: gravity.precision
    values: [double, mixed]
  snapshots:
    description: "N = 1000 in a 112 m box (Figs. 1, 2, 5; the paper has N = 5000, L = 250 m)"
    set: {n_particles: 1000, gravity.r_grav: 40.0}
    run: {orbits: 4, discard: 1}
    a_km: [130000, 145000]
    seeds: 1
