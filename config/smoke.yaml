# The smoke survey: every experiment, rule, table and figure of the workflow at toy size (N = 50, a few
# orbits, 2 seeds, 2 distances, 2 values per experiment), to check an installation end to end in minutes.
# Its numbers mean nothing physically. The test suite runs it: snakemake --configfile config/smoke.yaml
survey: smoke
label: smoke survey
reduced: >-
  toy size for testing the workflow: N = 50 (R_grav = 10 m), omega0/Omega = 100, 2.5 orbits (0.5 discarded),
  2 seeds, 2 distances, 2 values per experiment, clumps of >= 5 particles
seeds: 2
scene:
  n_particles: 50
  gravity.r_grav: 10.0
  impacts.omega0_over_omega: 100
run:
  orbits: 2.5
  discard: 0.5
  n_min: 5
  checkpoint_every: 1
  max_overlap: 0.5
a_km: [140000, 170000]
bootstrap: {samples: 50, confidence: 0.68, seed: 1}
steady_state: {a_km: 140000}
bench:
  orbits: 0.01
  repeats: 1
  accuracy:                      # the study's smoke size: seconds, its numbers mean nothing
    size: smoke
    orbits: 0.002
    repeats: 3
    samples: 2
    speeds: [0.001]
    energy_orbits: 0.2
    aggregate_orbits: 0.1
snapshot_figures: {seed: 1}

experiments:
  standard: {}
  omega0: {dim: omega0_over_omega, parameter: impacts.omega0_over_omega, values: [100, 200]}
  gravity_dt: {dim: dt_orbits, parameter: gravity.dt_orbits, values: [0.001, 0.005]}
  particles:
    dim: n_particles
    values:
      - {label: "50", set: {n_particles: 50, gravity.r_grav: 10.0}, q_H: 5.0}
      - {label: "80", set: {n_particles: 80, gravity.r_grav: 12.0}, q_H: 6.5}
  restitution:
    dim: eps_n
    values:
      - {label: "0.1", set: {impacts.restitution: constant, impacts.eps_n: 0.1}}
      - {label: bridges, set: {impacts.restitution: bridges}}
  friction:
    dim: k_f
    values:
      - {label: "0", set: {friction.law: none}}
      - {label: "0.1", set: {friction.law: coulomb, friction.k_f: 0.1}}
  sizes:
    dim: sizes
    values:
      - {label: identical, set: {}}
      - label: power_law
        set: {sizes.law: power_law, sizes.r_min: 0.5, sizes.r_max: 2.0, sizes.q: 3.0, gravity.r_grav: 8.7}
  optical_depth:
    dim: tau
    values:
      - {label: "0.1", set: {tau: 0.1}, q_H: 3.5, run: {orbits: 3}}
      - {label: "0.25", set: {tau: 0.25}, q_H: 5.0}
  density:
    dim: rho_eps
    values:
      - {label: "900_bridges", set: {}}
      - label: "450_bridges"
        set: {density: 450.0, sizes.radius: 2.0, gravity.r_grav: 20.0}
        a_km: [176000, 214000]
  aggregates:
    set: {friction.law: coulomb, friction.k_f: 0.1}
    run: {orbits: 3}
    a_km: [170000]
    seeds: 1
  gravity_method:
    dim: method
    values:
      - {label: constant_0.005, set: {gravity.expansion: constant, gravity.dt_orbits: 0.005}}
      - {label: linear_0.005, set: {gravity.expansion: linear, gravity.dt_orbits: 0.005}}
    set: {friction.law: coulomb, friction.k_f: 0.1}
    a_km: [170000]
    seeds: 1
  steps_per_impact: {dim: steps_per_impact, parameter: steps_per_impact, values: [50, 100]}
  stepping: {dim: stepping, parameter: stepping, values: [fast, paper]}
  integrator: {dim: integrator, parameter: integrator, values: [rk4_split, rk4_onset]}
  gravity_expansion: {dim: expansion, parameter: gravity.expansion, values: [linear, constant]}
  gravity_precision: {dim: precision, parameter: gravity.precision, values: [double, mixed]}
  snapshots:
    set: {n_particles: 80, gravity.r_grav: 12.0}
    a_km: [140000, 170000]
    seeds: 1
