# Numbers stated in the text, captions and equations of Karjalainen & Salo (2004)
# (our copy: /work/shared/reference/karjalainen-salo-2004.md), outside Tables 1-4.
# Each entry: id, figure or section, quantity, value (number or [low, high]), units, quote (verbatim
# substring of our copy of the paper, LaTeX included), plus kind and, where needed, note.
#   kind: result    - an outcome of the paper's simulations, to compare with ours
#         parameter - a setting of the paper's runs or analysis, to compare with our configuration
#         formula   - a coefficient of an analytic expression stated in the paper
#         observation - a number about the real rings quoted for context
# Units "1" = dimensionless; "orbits" = orbital periods 2*pi/Omega; "Omega" = in units of Omega.
values:

# ---------------------------------------------------------------- abstract
- id: abstract_standard_accretion_range
  section: abstract
  quantity: standard case, accretion from first transient aggregates to stable aggregates in every 50-orbit run
  value: [137000, 146000]
  units: km
  quote: 'we find accretion beyond $a = 137,000\text{--}146,000 \text{ km}$'
  kind: result
- id: abstract_perfect_accretion_r_p
  section: abstract
  quantity: r_p (mass ratio 1) below which accretion is perfect in the standard case
  value: 0.84
  units: '1'
  quote: 'the above limit for perfect accretion corresponds to $r_p < 0.84$'
  kind: result
- id: abstract_dissipation_friction_shift
  section: abstract
  quantity: inward shift of the accretion region for eps_n = 0.1, or for friction k_f = 0.1, relative to the standard case
  value: 5000
  units: km
  quote: 'Increased dissipation ($\epsilon_n = 0.1$), or inclusion of friction (tangential force 10% of normal force) shifts the accretion region inward by about 5000 km'
  kind: result
  note: 'compare the summary (section 5), which says "almost 10,000 km" for eps_n = 0.1'
- id: abstract_sizes_shift
  section: abstract
  quantity: inward shift of accretion for the q = 3 power law over a mass range of 1000, relative to identical particles
  value: 10000
  units: km
  quote: 'with a $q = 3$ power law extending over a mass range of 1000, accretion shifts inward by almost 10,000 km'
  kind: result
  note: '"almost" 10,000 km, i.e. an upper bound'
- id: abstract_run_length
  section: abstract
  quantity: duration of each survey run
  value: 50
  units: orbits
  quote: 'stable aggregates eventually form in every experiment lasting 50 orbital periods'
  kind: parameter

# ---------------------------------------------------------------- 1. Introduction
- id: roche_classical_coefficient
  section: '1'
  quantity: classical Roche limit a/R_p coefficient, eq. (1), times (rho_p/rho)^(1/3)
  value: 2.456
  units: '1'
  quote: '$$\frac{a}{R_p} = 2.456 \left(\frac{\rho_p}{\rho} \right)^{1/3}, \quad (1)$$'
  kind: formula
- id: roche_equal_spheres_coefficient
  section: '1'
  quantity: zero net attraction of two equal synchronously rotating spheres, a/R_p coefficient, eq. (2)
  value: 2.29
  units: '1'
  quote: '$$\frac{a}{R_p} = 2.29 \left(\frac{\rho_p}{\rho} \right)^{1/3}. \quad (2)$$'
  kind: formula
- id: roche_small_on_large_coefficient
  section: '1'
  quantity: zero net attraction of a small particle on a much larger synchronous particle, a/R_p coefficient, eq. (3)
  value: 1.44
  units: '1'
  quote: '$$\frac{a}{R_p} = 1.44 \left(\frac{\rho_p}{\rho} \right)^{1/3} \quad (3)$$'
  kind: formula
- id: roche_equal_spheres_distance_ice
  section: '1'
  quantity: distance of eq. (2) for ice, rho = 900 kg m^-3 (equals r_p = 1 for mass ratio 1)
  value: 122000
  units: km
  quote: 'the estimates (2) and (3) correspond to 122,000 and 77,000 km for Saturn''s rings'
  kind: formula
- id: roche_small_on_large_distance_ice
  section: '1'
  quantity: distance of eq. (3) for ice, rho = 900 kg m^-3 (r_p = 1 for infinite mass ratio)
  value: 77000
  units: km
  quote: 'the estimates (2) and (3) correspond to 122,000 and 77,000 km for Saturn''s rings'
  kind: formula
- id: r_p_prefactor_eq6
  section: '1'
  quantity: r_p of an identical pair at a = 1e8 m and rho = 900 kg m^-3, eq. (6) prefactor (r_p scales as rho^-1/3 a^-1)
  value: 0.77
  units: '1'
  quote: '$$r_p = 0.77 \left(\frac{\rho}{900 \text{ kg m}^{-3}} \right)^{-1/3} \left(\frac{a}{10^8 \text{ m}} \right)^{-1}'
  kind: formula
- id: ohtsuki_sticking_cutoff_r_p
  section: '1'
  quantity: r_p above which the sticking probability (Ohtsuki 1993, 3-body) drops rapidly toward zero
  value: 0.6667
  units: '1'
  quote: 'the probability drops rapidly toward zero for $r_p > 2/3$'
  kind: formula
  note: value is 2/3

# ---------------------------------------------------------------- 2. Method
- id: fig1_r_grav_particle_radii
  figure: Fig. 1
  quantity: radius of the gravity calculation region R_grav, for N = 500 to 5000 respectively
  value: [30, 70]
  units: particle radii
  quote: 'the used R_{grav} range between 30–70 particle radii (for $N = 500$ –5000, respectively)'
  kind: parameter
- id: n_particles_max
  section: '2'
  quantity: largest number of simulation particles used
  value: 5000
  units: '1'
  quote: 'we limit to a fairly small number of particles, $N \leq 5000$'
  kind: parameter
- id: bridges_exponent
  section: '2'
  quantity: exponent of the Bridges et al. eps_n(v_n) law, eq. (19)
  value: -0.234
  units: '1'
  quote: '$$\epsilon_n(v_n) = \max \left[\left(\frac{v_n}{v_c} \right)^{-0.234}, 0.25 \right], \quad (19)$$'
  kind: parameter
- id: bridges_floor
  section: '2'
  quantity: lower bound of eps_n in the Bridges et al. law, eq. (19) (eps_n = 1 for v_n < v_c)
  value: 0.25
  units: '1'
  quote: '$$\epsilon_n(v_n) = \max \left[\left(\frac{v_n}{v_c} \right)^{-0.234}, 0.25 \right], \quad (19)$$'
  kind: parameter
- id: bridges_v_c
  section: '2'
  quantity: velocity scale v_c of the Bridges et al. law
  value: 0.0077
  units: cm s^-1
  quote: 'this type of relation with $v_c \approx 0.0077 \text{ cm s}^{-1}$'
  kind: parameter
- id: supulver_eps_t
  section: '2'
  quantity: tangential coefficient of restitution of ice in glancing 1 cm/s impacts (Supulver et al. 1995)
  value: 0.9
  units: '1'
  quote: '$\epsilon_t \approx 0.9$ for glancing 1 cm/sec impacts of ice particles'
  kind: observation
- id: friction_k_f_plausible_range
  section: '2'
  quantity: plausible friction coefficient k_f implied by eps_t ~ 0.9
  value: [0.01, 0.1]
  units: '1'
  quote: 'which indicates a rather small k_f , perhaps of the order of 0.01 – 0.1 .'
  kind: parameter
- id: impact_duration_stretch_factor
  section: '2'
  quantity: factor by which the simulated impact duration exceeds actual impact durations (<~ 1 s)
  value: 50
  units: '1'
  quote: 'we typically employ impact durations which are about a factor of 50 larger'
  kind: parameter
- id: rk4_step_orbits
  section: '2'
  quantity: RK4 time step (order of magnitude)
  value: 1.0e-5
  units: orbits
  quote: 'employing time steps of the order of 10^{-5} orbital periods (to ensure about 50 steps/impact duration)'
  kind: parameter
- id: rk4_steps_per_impact
  section: '2'
  quantity: RK4 steps per impact duration
  value: 50
  units: '1'
  quote: 'employing time steps of the order of 10^{-5} orbital periods (to ensure about 50 steps/impact duration)'
  kind: parameter
- id: size_distribution_law
  section: '2'
  quantity: power-law index q of dN/dr ~ r^-q and size limits 0.5 m < r < 5.0 m, eq. (22)
  value: 3
  units: '1'
  quote: 'where $q = 3$ and $0.5 \text{ m} < r < 5.0 \text{ m}$'
  kind: parameter
- id: size_distribution_r_min
  section: '2'
  quantity: smallest particle radius of the size distribution
  value: 0.5
  units: m
  quote: 'where $q = 3$ and $0.5 \text{ m} < r < 5.0 \text{ m}$'
  kind: parameter
- id: size_distribution_r_max
  section: '2'
  quantity: largest particle radius of the size distribution
  value: 5.0
  units: m
  quote: 'where $q = 3$ and $0.5 \text{ m} < r < 5.0 \text{ m}$'
  kind: parameter
- id: r_p_ratio_mu1000
  section: '2'
  quantity: r_p for mass ratio mu = 1000 divided by r_p for mu = 1 (same distance and density)
  value: 0.69
  units: '1'
  quote: 'the r_p parameter is about 0.69 times that for an identical particle pair with $\mu = 1$'
  kind: formula
- id: r_p_ratio_mu_infinite
  section: '2'
  quantity: r_p reduction for mu -> infinity (size range down to ~1 cm)
  value: 0.63
  units: '1'
  quote: 'practically identical to that for $\mu \rightarrow \infty$, or about 0.63'
  kind: formula
- id: standard_n_particles
  section: '2'
  quantity: standard number of identical particles (radius 1 m)
  value: 500
  units: '1'
  quote: 'In our standard simulation model $N = 500$ identical particles with 1-m radius are simulated'
  kind: parameter
- id: standard_particle_radius
  section: '2'
  quantity: standard particle radius
  value: 1
  units: m
  quote: 'In our standard simulation model $N = 500$ identical particles with 1-m radius are simulated'
  kind: parameter
- id: standard_tau
  section: '2'
  quantity: standard optical depth
  value: 0.25
  units: '1'
  quote: 'The optical depth $\tau = 0.25$ and the internal density of particles is 900 kg m^{-3}'
  kind: parameter
- id: standard_density
  section: '2'
  quantity: standard internal density of particles (solid ice)
  value: 900
  units: kg m^-3
  quote: 'The optical depth $\tau = 0.25$ and the internal density of particles is 900 kg m^{-3}'
  kind: parameter
- id: standard_surface_density
  section: '2'
  quantity: standard surface density (Sigma = 4/3 tau rho r)
  value: 300
  units: kg m^-2
  quote: 'yielding a surface density of 300 kg m^{-2}'
  kind: parameter
- id: standard_gravity_dt
  section: '2'
  quantity: standard gravity update interval Delta T
  value: 0.001
  units: orbits
  quote: 'The time step ΔT for gravitational calculation is 0.001 orbital periods'
  kind: parameter
- id: standard_omega0_over_omega
  section: '2'
  quantity: standard spring constant, omega_0/Omega
  value: 400
  units: '1'
  quote: 'corresponds to $\omega_0/\Omega = 400$ (impact duration $T_{\text{dur}} = 1/800$ orbital periods)'
  kind: parameter
- id: standard_impact_duration
  section: '2'
  quantity: standard impact duration T_dur = 1/800 orbital periods
  value: 0.00125
  units: orbits
  quote: 'corresponds to $\omega_0/\Omega = 400$ (impact duration $T_{\text{dur}} = 1/800$ orbital periods)'
  kind: parameter
- id: seeds_per_point
  section: '2'
  quantity: number of simulations (random seeds) per parameter set and distance
  value: 20
  units: '1'
  quote: 'a series of 20 simulations is performed for each set of parameters'
  kind: parameter
- id: survey_distance_range
  section: '2'
  quantity: saturnocentric distances of the survey
  value: [120000, 150000]
  units: km
  quote: 'The simulations are performed for saturnocentric distances between 120,000–150,000 km (r_p between 1.0–0.8, respectively)'
  kind: parameter
- id: survey_r_p_range
  section: '2'
  quantity: r_p (mass ratio 1) at 120,000 and 150,000 km respectively
  value: [0.8, 1.0]
  units: '1'
  quote: 'The simulations are performed for saturnocentric distances between 120,000–150,000 km (r_p between 1.0–0.8, respectively)'
  kind: formula
  note: r_p = 1.0 at 120,000 km and 0.8 at 150,000 km

# ---------------------------------------------------------------- 3. Detecting accretion
- id: toomre_q_wake_threshold
  section: '3'
  quantity: Toomre Q below which wakes form
  value: 2
  units: '1'
  quote: 'so that Q falls below about 2'
  kind: result
- id: wake_tilt_angle
  section: '3'
  quantity: average tilt of wakes with respect to the tangential direction (Keplerian)
  value: 20
  units: deg
  quote: 'corresponding to about 20° for the Keplerian case'
  kind: result
- id: lambda_cr_a_ring
  section: '3'
  quantity: expected Toomre critical wavelength lambda_cr in the A ring
  value: [50, 100]
  units: m
  quote: 'For Saturn''s A ring the expected $\lambda_{\text{cr}} \sim 50$ – 100 m'
  kind: formula
- id: fig2_n_particles
  figure: Fig. 2
  quantity: number of particles in the Fig. 2 snapshot runs (otherwise standard)
  value: 5000
  units: '1'
  quote: 'Standard simulation values, i.e., identical particles, velocity-dependent coefficient of restitution, $\tau = 0.25$, and $k_f = 0$ are used, except that $N = 5000$'
  kind: parameter
- id: fig2_box_size
  figure: Fig. 2
  quantity: width L of the calculation region (N = 5000, tau = 0.25)
  value: 250
  units: m
  quote: 'The size $L = 250$ m.'
  kind: parameter
- id: fig2_l_over_lambda_cr_130000
  figure: Fig. 2
  quantity: L/lambda_cr at a = 130,000 km (N = 5000, L = 250 m)
  value: 5.48
  units: '1'
  quote: '$L/\lambda_{cr} = 5.48$ and 3.95 for $a = 130,000$ and $145,000$ km, respectively'
  kind: formula
- id: fig2_l_over_lambda_cr_145000
  figure: Fig. 2
  quantity: L/lambda_cr at a = 145,000 km (N = 5000, L = 250 m)
  value: 3.95
  units: '1'
  quote: '$L/\lambda_{cr} = 5.48$ and 3.95 for $a = 130,000$ and $145,000$ km, respectively'
  kind: formula
- id: fig2_q_h
  figure: Fig. 2
  quantity: Renyi exponent q_H for the H_q values shown on the frames
  value: 5
  units: '1'
  quote: 'calculated with $q_H = 5$, $m_x = m_y = 32$'
  kind: parameter
- id: fig2_m_x
  figure: Fig. 2
  quantity: Renyi subdivisions m_x = m_y
  value: 32
  units: '1'
  quote: 'calculated with $q_H = 5$, $m_x = m_y = 32$'
  kind: parameter
- id: method1_clump_survival_orbits
  figure: Fig. 3
  quantity: minimum survival of a visually detected clump, solid and dashed curves of Fig. 3a
  value: [2, 8]
  units: orbits
  quote: 'surviving at least two (solid line), or eight (dashed line) orbital periods'
  kind: parameter
- id: discard_orbits_standard
  section: '3'
  quantity: initial orbits discarded for tau >= 0.25
  value: 10
  units: orbits
  quote: 'In the standard case with $\tau = 0.25$, or with $\tau > 0.25$, we discard the first 10 orbital periods'
  kind: parameter
- id: discard_orbits_low_tau
  section: '3'
  quantity: initial orbits discarded for tau = 0.1 and 0.05
  value: 16
  units: orbits
  quote: 'and 0.05, we discard 16 orbital periods'
  kind: parameter
- id: snapshot_interval
  section: '3'
  quantity: interval of stored particle-position snapshots used for clump detection
  value: 2
  units: orbits
  quote: 'snapshots of particle positions stored every two orbital periods'
  kind: parameter
- id: diagnostics_per_orbit
  section: '3'
  quantity: storage rate of impact frequency and velocity dispersion
  value: 10
  units: per orbit
  quote: '(stored about 10 times/orbital period)'
  kind: parameter
- id: fig3_seeds
  figure: Fig. 3
  quantity: simulations with different seeds per distance
  value: 20
  units: '1'
  quote: 'For each distance 20 simulations with different seed were performed, each lasting 50 orbital periods.'
  kind: parameter
- id: fig3_run_length
  figure: Fig. 3
  quantity: duration of each run
  value: 50
  units: orbits
  quote: 'For each distance 20 simulations with different seed were performed, each lasting 50 orbital periods.'
  kind: parameter
- id: fig3_discarded_orbits
  figure: Fig. 3
  quantity: initial orbital periods discarded from the analysis
  value: 10
  units: orbits
  quote: 'In each case, the 10 initial orbital periods are discarded from the analysis.'
  kind: parameter
- id: fig3_m_x
  figure: Fig. 3
  quantity: Renyi subdivisions m_x = m_y for Fig. 3c
  value: 10
  units: '1'
  quote: 'The parameters $m_x = m_y = 10$ and $q_H = 5$ are adopted.'
  kind: parameter
- id: fig3_q_h
  figure: Fig. 3
  quantity: Renyi exponent q_H for Fig. 3c
  value: 5
  units: '1'
  quote: 'The parameters $m_x = m_y = 10$ and $q_H = 5$ are adopted.'
  kind: parameter
- id: standard_renyi_m
  section: '3'
  quantity: number of Renyi subregions m for N = 500 (q_H = 5), about 5 particles per subregion
  value: 100
  units: '1'
  quote: 'For our standard $N = 500$ particle case we choose $q_H = 5$, and $m = 100$, corresponding to the average number of 5 particles/subregion'
  kind: parameter
- id: renyi_particles_per_subregion
  section: '3'
  quantity: average number of particles per Renyi subregion (kept for all N)
  value: 5
  units: '1'
  quote: 'In this case m is again chosen to yield the same average number of 5 particles/subregion.'
  kind: parameter
- id: fig5_q_h
  figure: Fig. 5
  quantity: Renyi exponent q_H for the H_q time series of the Fig. 2 runs (with m_x = m_y = 32)
  value: 5
  units: '1'
  quote: 'Parameters $q_H = 5$ and $m_x = m_y = 32$ were used.'
  kind: parameter

# ---------------------------------------------------------------- 4.1 Scaling with r_p
- id: eps_critical
  section: '4.1'
  quantity: critical constant coefficient of restitution for tau -> 0
  value: 0.627
  units: '1'
  quote: '($\epsilon_{cr} = 0.627$ for $\tau \rightarrow 0$'
  kind: formula
- id: v_grav_over_v_esc_coefficient
  section: '4.1'
  quantity: coefficient of v_grav/v_esc ~ 2.6 Q r_p^(-3/2) tau, eq. (27)
  value: 2.6
  units: '1'
  quote: '$$v_{\text{grav}}/v_{\text{esc}} \approx 2.6 Q r_p^{-3/2} \tau. \quad (27)$$'
  kind: formula
- id: fig6_density_pair
  figure: Fig. 6
  quantity: internal densities compared in the r_p scaling check (450 against 900)
  value: [450, 900]
  units: kg m^-3
  quote: 'performed with $\rho = 450 \text{ kg m}^{-3}$ and 900 kg m^{-3}'
  kind: parameter
- id: fig6_radius_box_factor
  figure: Fig. 6
  quantity: factor by which particle radius and box size are increased for rho = 450 kg m^-3
  value: 2
  units: '1'
  quote: 'the particle radius and size of the calculation region have both been increased by a factor of two'
  kind: parameter
- id: fig6_r_p_shift
  figure: Fig. 6
  quantity: shift in r_p between the rho = 450 and 900 kg m^-3 curves (Bridges law)
  value: 1
  units: percent
  quote: 'of the order of only one percent in r_p'
  kind: result
- id: density_scaling_exponent
  section: '4.1'
  quantity: exponent of the density scaling of accretion distances, eq. (28), a_acc ~ (rho/900)^(-1/3)
  value: -0.3333
  units: '1'
  quote: '\left(\frac{\rho}{900 \text{ kg m}^{-3}} \right)^{-1/3}. \quad (28)$$'
  kind: result
  note: value is -1/3

# ---------------------------------------------------------------- 4.2 Simulation parameters
- id: impact_duration_insensitive_below
  section: '4.2.1'
  quantity: impact duration below which earlier results were insensitive to the spring constant
  value: 0.01
  units: orbits
  quote: '(say less than 0.01 orbital periods)'
  kind: result
- id: overlap_coefficient_eq29
  section: '4.2.1'
  quantity: coefficient of the residual overlap xi/(r+r') ~ 3 (omega_0/Omega)^-2 r_p^-3 of a pair in contact, eq. (29)
  value: 3
  units: '1'
  quote: '$$\frac{\xi}{r+r''} \sim 3(\omega_0/\Omega)^{-2} r_p^{-3}, \quad (29)$$'
  kind: formula
- id: fig7a_omega0_range
  figure: Fig. 7a
  quantity: range of omega_0/Omega checked
  value: [100, 3200]
  units: '1'
  quote: 'extending from $\omega_0/\Omega = 100$ to 3200'
  kind: parameter
- id: omega0_3200_impact_duration
  section: '4.2.1'
  quantity: impact duration for omega_0/Omega = 3200 (order of magnitude)
  value: 10
  units: s
  quote: 'the last value corresponding to an impact duration of the order of just 10 seconds'
  kind: formula
- id: omega0_standard_accuracy
  section: '4.2.1'
  quantity: accuracy of accretion distances with the standard omega_0/Omega = 400
  value: 1
  units: percent
  quote: 'our standard $\omega_0/\Omega = 400$ can be expected to give correct distances for accretion with about 1% accuracy'
  kind: result
- id: gravity_dt_long_shift
  section: '4.2.2'
  quantity: outward shift of the accretion boundary with Delta T = 0.005 orbits (5 x standard), upper bound
  value: 0.5
  units: percent
  quote: '(0.005 orbital periods = 5 times our standard value), the difference being however less than 0.5%'
  kind: result
- id: cpu_scaling_exponent_n
  section: '4.2.3'
  quantity: exponent of N in the CPU time of direct particle-particle gravity
  value: 2
  units: '1'
  quote: 'which scales $\propto N^2$ with the used method of direct particle–particle gravity'
  kind: result
- id: wake_box_requirement
  section: '4.2.3'
  quantity: tangential box size needed for full wake strength (Salo 1995), in lambda_cr
  value: 4
  units: lambda_cr
  quote: 'a simulation region covering at least about $4\lambda_{cr}$ in the tangential direction, combined with $R_{grav} > 2\lambda_{cr}$'
  kind: formula
- id: wake_r_grav_requirement
  section: '4.2.3'
  quantity: R_grav needed for full wake strength (Salo 1995), in lambda_cr
  value: 2
  units: lambda_cr
  quote: 'a simulation region covering at least about $4\lambda_{cr}$ in the tangential direction, combined with $R_{grav} > 2\lambda_{cr}$'
  kind: formula
- id: fig7_l_over_lambda_cr_coefficient
  section: '4.2.3'
  quantity: coefficient of L/lambda_cr ~ 1.7 sqrt(N/500) in the Fig. 7 runs
  value: 1.7
  units: '1'
  quote: '$L/\lambda_{cr} \approx 1.7\sqrt{N/500}$, varying from 1.7 to 5.4 as N increases'
  kind: formula
- id: fig7_l_over_lambda_cr_range
  section: '4.2.3'
  quantity: L/lambda_cr for N = 500 to 5000
  value: [1.7, 5.4]
  units: '1'
  quote: '$L/\lambda_{cr} \approx 1.7\sqrt{N/500}$, varying from 1.7 to 5.4 as N increases'
  kind: formula
- id: fig7_q_increase_n500_vs_5000
  section: '4.2.3'
  quantity: increase of Toomre Q from the small box (N = 5000 -> 500)
  value: 20
  units: percent
  quote: 'leading to about 20% increase in the resulting Q parameter'
  kind: result
- id: fig7c_q_h_n500
  figure: Fig. 7c
  quantity: Renyi exponent q_H for N = 500
  value: 5
  units: '1'
  quote: '$q_H = 5, 6.5, 7.5$, and 9.0 for $N = 500, 1000, 2000$, and 5000 , respectively'
  kind: parameter
- id: fig7c_q_h_n1000
  figure: Fig. 7c
  quantity: Renyi exponent q_H for N = 1000
  value: 6.5
  units: '1'
  quote: '$q_H = 5, 6.5, 7.5$, and 9.0 for $N = 500, 1000, 2000$, and 5000 , respectively'
  kind: parameter
- id: fig7c_q_h_n2000
  figure: Fig. 7c
  quantity: Renyi exponent q_H for N = 2000
  value: 7.5
  units: '1'
  quote: '$q_H = 5, 6.5, 7.5$, and 9.0 for $N = 500, 1000, 2000$, and 5000 , respectively'
  kind: parameter
- id: fig7c_q_h_n5000
  figure: Fig. 7c
  quantity: Renyi exponent q_H for N = 5000
  value: 9.0
  units: '1'
  quote: '$q_H = 5, 6.5, 7.5$, and 9.0 for $N = 500, 1000, 2000$, and 5000 , respectively'
  kind: parameter

# ---------------------------------------------------------------- 4.3 Physical parameters
- id: steady_state_distance
  section: '4.3'
  quantity: common distance of the steady-state properties of Tables 3 and 4
  value: 130000
  units: km
  quote: 'for a common distance $a = 130,000$ km, characterizing the steady-state properties'
  kind: parameter
- id: c_local_neighbours
  section: '4.3'
  quantity: number of nearest neighbours used for the local velocity dispersion c_local
  value: 10
  units: '1'
  quote: '(using 10 nearest neighbors; see Salo, 1995)'
  kind: parameter
- id: eps01_relative_shift
  section: '4.3.1'
  quantity: inward shift of accretion for eps_n = 0.1 relative to eps_n(v_n), fraction of distance
  value: 10
  units: percent
  quote: 'with the smaller elasticity, $\epsilon_n = 0.1$, accretion occurs almost 10% closer to the'
  kind: result
  note: '"almost" 10 %, i.e. an upper bound'
- id: eps01_vs_05_impact_frequency_ratio
  section: '4.3.1'
  quantity: impact frequency ratio, eps_n = 0.1 over eps_n = 0.5, at 130,000 km
  value: 2
  units: '1'
  quote: 'Also impact frequency is enhanced, by about a factor of two between $\epsilon_n = 0.1$ and 0.5'
  kind: result
- id: eps_eff_example
  section: '4.3.2'
  quantity: effective eps for eps_n = 0.5 and eps_t = 0.4, eq. (31)
  value: 0.1
  units: '1'
  quote: 'if $\epsilon_n = 0.5$ and $\epsilon_t = 0.4$, this would imply $\epsilon_{\text{eff}} \approx 0.1$'
  kind: formula
- id: k_f_01_eps_t_equivalent
  section: '4.3.2'
  quantity: eps_t corresponding roughly to k_f = 0.1 for eps_n = 0.5 and v_t ~ v_n, eq. (20)
  value: 0.4
  units: '1'
  quote: 'the value $k_f = 0.1$ corresponds roughly to $\epsilon_t = 0.4$'
  kind: formula
- id: sizes_shift_section
  section: '4.3.3'
  quantity: inward shift of the accretion boundary, power-law sizes (mass ratio 1000) against identical particles
  value: 10000
  units: km
  quote: 'our size distribution with maximal mass ratio of 1000 leads to an almost 10,000 km inward shift in the accretion boundary (Fig. 9)'
  kind: result
  note: '"almost" 10,000 km; the summary says "about 8000 km"'
- id: sizes_r_p_identical
  section: '4.3.3'
  quantity: r_p (identical-particle formula) of the accretion boundary, identical particles
  value: 0.83
  units: '1'
  quote: 'the shift in accretion distance corresponds to $r_p = 0.83 \rightarrow 0.91$'
  kind: result
- id: sizes_r_p_power_law
  section: '4.3.3'
  quantity: r_p (identical-particle formula) of the accretion boundary, power-law size distribution
  value: 0.91
  units: '1'
  quote: 'the shift in accretion distance corresponds to $r_p = 0.83 \rightarrow 0.91$'
  kind: result
- id: r_p_ratio_mu1000_section
  section: '4.3.3'
  quantity: ratio of r_p for mu = 1000 to r_p for identical particles
  value: 0.7
  units: '1'
  quote: 'they would differ by a factor of 0.7, see Section 2'
  kind: formula
- id: a_ring_outer_tau
  section: '4.3.4'
  quantity: optical depth of the outer A ring
  value: [0.5, 0.6]
  units: '1'
  quote: 'The optical depth at the outer parts of Saturn''s A ring is about 0.5–0.6'
  kind: observation
- id: low_tau_run_length
  section: '4.3.4'
  quantity: duration of the tau = 0.05 and 0.1 runs (instead of 50 orbits)
  value: 1000
  units: orbits
  quote: 'the simulations of low τ were continued for 1000 orbital periods instead of 50 orbits'
  kind: parameter
- id: fig10_sigma_tau005
  figure: Fig. 10
  quantity: surface density for tau = 0.05
  value: 60
  units: kg m^-2
  quote: '$\tau = 0.05, 0.10, 0.25, 0.50,$ and 0.75 corresponding to surface density $\Sigma = 60, 120, 300, 600,$ and 900 kg m^{-2}'
  kind: parameter
- id: fig10_sigma_tau010
  figure: Fig. 10
  quantity: surface density for tau = 0.10
  value: 120
  units: kg m^-2
  quote: '$\tau = 0.05, 0.10, 0.25, 0.50,$ and 0.75 corresponding to surface density $\Sigma = 60, 120, 300, 600,$ and 900 kg m^{-2}'
  kind: parameter
- id: fig10_sigma_tau025
  figure: Fig. 10
  quantity: surface density for tau = 0.25
  value: 300
  units: kg m^-2
  quote: '$\tau = 0.05, 0.10, 0.25, 0.50,$ and 0.75 corresponding to surface density $\Sigma = 60, 120, 300, 600,$ and 900 kg m^{-2}'
  kind: parameter
- id: fig10_sigma_tau050
  figure: Fig. 10
  quantity: surface density for tau = 0.50
  value: 600
  units: kg m^-2
  quote: '$\tau = 0.05, 0.10, 0.25, 0.50,$ and 0.75 corresponding to surface density $\Sigma = 60, 120, 300, 600,$ and 900 kg m^{-2}'
  kind: parameter
- id: fig10_sigma_tau075
  figure: Fig. 10
  quantity: surface density for tau = 0.75
  value: 900
  units: kg m^-2
  quote: '$\tau = 0.05, 0.10, 0.25, 0.50,$ and 0.75 corresponding to surface density $\Sigma = 60, 120, 300, 600,$ and 900 kg m^{-2}'
  kind: parameter
- id: fig10_run_length_low_tau
  figure: Fig. 10
  quantity: duration of the tau = 0.05 and 0.10 runs
  value: 1000
  units: orbits
  quote: 'Simulations for the optical depths 0.05 and 0.10 were extended to 1000 orbital revolutions'
  kind: parameter
- id: fig10_q_h_tau005
  figure: Fig. 10
  quantity: scaled Renyi exponent q_H for tau = 0.05
  value: 2
  units: '1'
  quote: 'The scaled values for q_H were 2, 3.5, 5.0, 8.0, and 13, in the order of increasing τ .'
  kind: parameter
- id: fig10_q_h_tau010
  figure: Fig. 10
  quantity: scaled Renyi exponent q_H for tau = 0.10
  value: 3.5
  units: '1'
  quote: 'The scaled values for q_H were 2, 3.5, 5.0, 8.0, and 13, in the order of increasing τ .'
  kind: parameter
- id: fig10_q_h_tau025
  figure: Fig. 10
  quantity: scaled Renyi exponent q_H for tau = 0.25
  value: 5.0
  units: '1'
  quote: 'The scaled values for q_H were 2, 3.5, 5.0, 8.0, and 13, in the order of increasing τ .'
  kind: parameter
- id: fig10_q_h_tau050
  figure: Fig. 10
  quantity: scaled Renyi exponent q_H for tau = 0.50
  value: 8.0
  units: '1'
  quote: 'The scaled values for q_H were 2, 3.5, 5.0, 8.0, and 13, in the order of increasing τ .'
  kind: parameter
- id: fig10_q_h_tau075
  figure: Fig. 10
  quantity: scaled Renyi exponent q_H for tau = 0.75
  value: 13
  units: '1'
  quote: 'The scaled values for q_H were 2, 3.5, 5.0, 8.0, and 13, in the order of increasing τ .'
  kind: parameter
- id: fig11_omega_acc_upper_limit
  figure: Fig. 11
  quantity: upper limit of the accretion frequency omega_acc, in units of the orbital frequency Omega/2pi (1/2 x Omega/2pi, from snapshots every 2 orbits; dashed line of Fig. 11a)
  value: 0.5
  units: orbits^-1
  quote: 'The ω_{acc} is also limited from above to $\frac{1}{2} \times \frac{\Omega}{2\pi}$, since snapshots taken only every two orbital periods are studied.'
  kind: parameter
- id: fig11_runs_per_average
  figure: Fig. 11
  quantity: runs averaged for omega_acc at each distance and tau
  value: 20
  units: '1'
  quote: 'Since 20 runs are employed in taking the average for each distance and τ'
  kind: parameter

# ---------------------------------------------------------------- 4.4 / Fig. 12 Rotation and shape
- id: fig12_distance_range
  figure: Fig. 12
  quantity: distances of the aggregate examples
  value: [137000, 200000]
  units: km
  quote: 'In (a) examples of aggregates formed at different distances ($a = 137,000$ – $200,000$ km).'
  kind: parameter
- id: fig12_k_f
  figure: Fig. 12
  quantity: friction coefficient of the rotation/shape runs (otherwise standard)
  value: 0.1
  units: '1'
  quote: 'The standard simulation case, except with $k_f = 0.1$ was studied'
  kind: parameter
- id: fig12_particles_in_aggregate
  figure: Fig. 12
  quantity: particles collected into the single aggregate in each example
  value: 500
  units: '1'
  quote: 'in each case all 500 particles had accumulated into a single aggregate'
  kind: result
- id: fig12_snapshot_time
  figure: Fig. 12
  quantity: time of the projections and the end of the rotation runs
  value: 100
  units: orbits
  quote: 'The projections of the particle distributions to the equatorial plane are shown after 100 orbital periods'
  kind: parameter
- id: fig12_tilt_r_p
  figure: Fig. 12
  quantity: r_p below which the spin axis deviates increasingly from the vertical
  value: 0.7
  units: '1'
  quote: 'the deviation of \hat{c} from perpendicular direction tend to increase for larger distances ($r_p < 0.7$)'
  kind: result
- id: fig12_long_axis
  figure: Fig. 12
  quantity: typical long axis of the aggregates (N = 500)
  value: [20, 30]
  units: m
  quote: 'their typical long axis are 20–30 m'
  kind: result
- id: fig12_error_bar_window
  figure: Fig. 12
  quantity: window of the standard deviations in Fig. 12b (last orbits of the run)
  value: 10
  units: orbits
  quote: 'Error bars denote standard deviation which are calculated from the last 10 orbits.'
  kind: parameter
- id: fig12_synchronous_200000
  figure: Fig. 12
  quantity: distance of the aggregate that is synchronous but with a tilted rotation axis
  value: 200000
  units: km
  quote: 'Aggregate at distance 200,000 km is also in synchronous rotation but its rotational axis is tilted.'
  kind: result
- id: fig12_roche_b_over_a
  figure: Fig. 12
  quantity: axis ratio b/a of the most elongated stable Roche ellipsoid (arrows in Fig. 12b)
  value: 0.511
  units: '1'
  quote: 'the most elongated stable Roche ellipsoid with $b/a = 0.511$, $c/a = 0.483$'
  kind: formula
- id: fig12_roche_c_over_a
  figure: Fig. 12
  quantity: axis ratio c/a of the most elongated stable Roche ellipsoid (arrows in Fig. 12b)
  value: 0.483
  units: '1'
  quote: 'the most elongated stable Roche ellipsoid with $b/a = 0.511$, $c/a = 0.483$'
  kind: formula
- id: rotation_aggregates_begin
  section: '4.4'
  quantity: distance beyond which aggregates form in the k_f = 0.1 rotation runs
  value: 137000
  units: km
  quote: 'the aggregate formation starts beyond $a = 137,000$ km'
  kind: result
- id: rotation_mean_spin_inside
  section: '4.4'
  quantity: vertical mean particle spin omega_z/Omega slightly inside 137,000 km (k_f = 0.1)
  value: 0.6
  units: '1'
  quote: 'amounting to $\omega_z/\Omega \sim 0.6$, being about twice as large as in the case of non-gravitating particles'
  kind: result
- id: rotation_mean_spin_gravity_factor
  section: '4.4'
  quantity: ratio of that mean spin to the non-gravitating case
  value: 2
  units: '1'
  quote: 'amounting to $\omega_z/\Omega \sim 0.6$, being about twice as large as in the case of non-gravitating particles'
  kind: result
- id: rotation_aggregate_synchronous
  section: '4.4'
  quantity: spin omega_z/Omega of the eventually formed aggregates (synchronous rotation)
  value: 1
  units: '1'
  quote: 'The rotational state of the eventually formed aggregates is found to be almost exactly synchronous.'
  kind: result
  note: synchronous rotation means omega_z = Omega (spins measured in the inertial frame, eq. 17)
- id: rotation_run_length
  section: '4.4'
  quantity: duration of the rotation runs
  value: 100
  units: orbits
  quote: 'even in the end of the simulations (100 orbital periods)'
  kind: parameter

# ---------------------------------------------------------------- 5. Summary
- id: summary_accretion_onset
  section: '5'
  quantity: standard case, distance where particle groups start forming
  value: 136000
  units: km
  quote: 'the particle groups start forming at distance $a = 136,000 \text{ km}$'
  kind: result
  note: Tables 1-2 give 137,000 km for the standard case; the abstract gives 137,000 km
- id: summary_continuous_accretion
  section: '5'
  quantity: standard case, distance beyond which stable groups form in practically all experiments
  value: 145000
  units: km
  quote: 'only beyond $145,000 \text{ km}$, corresponding to $r_p \approx 0.84$, are stable groups seen in practically all separate experiments'
  kind: result
  note: Tables 1-2 give 146,000 km (r_p 0.835) for the standard case
- id: summary_continuous_r_p
  section: '5'
  quantity: r_p (mass ratio 1) of the continuous-accretion boundary, standard case
  value: 0.84
  units: '1'
  quote: 'only beyond $145,000 \text{ km}$, corresponding to $r_p \approx 0.84$, are stable groups seen in practically all separate experiments'
  kind: result
- id: summary_eps01_shift
  section: '5'
  quantity: inward shift of accretion for eps_n = 0.1 relative to eps_n(v_n)
  value: 10000
  units: km
  quote: 'for $\epsilon_n = 0.1$ the accretion is moved closer to planet by almost $10,000 \text{ km}$'
  kind: result
  note: 'the abstract says "about 5000 km"'
- id: summary_eps01_perfect_r_p
  section: '5'
  quantity: r_p (mass ratio 1) below which accretion is perfect for eps_n = 0.1
  value: 0.87
  units: '1'
  quote: '(perfect accretion takes place for $r_p < 0.87$)'
  kind: result
- id: summary_sizes_shift
  section: '5'
  quantity: inward shift of the transition for the power-law size distribution (q = 3, 0.5-5 m) against identical particles
  value: 8000
  units: km
  quote: 'about 8000 km in comparison to identical particles (for $q = 3$, and $0.5 \text{ m} < r < 5 \text{ m}$)'
  kind: result
  note: 'section 4.3.3 and the abstract say "almost 10,000 km"'
- id: summary_density_scaling
  section: '5'
  quantity: exponent of (rho/900 kg m^-3) in the scaling of accretion distances
  value: -0.3333
  units: '1'
  quote: 'For different internal densities these distances scale with $(\rho/900 \text{ kg m}^{-3})^{-1/3}$.'
  kind: result
  note: value is -1/3
- id: summary_high_tau_timescale
  section: '5'
  quantity: accretion time scale at moderately large tau (clumping of wakes)
  value: 10
  units: orbits
  quote: 'in a very short time scale ~ 10 orbital periods'
  kind: result
- id: a_ring_outer_edge
  section: '5'
  quantity: outer edge of Saturn's main rings (A ring)
  value: 136800
  units: km
  quote: 'the outer edge of the Saturn''s main ring at $a = 136,800 \text{ km}$'
  kind: observation
- id: a_ring_asymmetry_peak
  section: '5'
  quantity: distance of the peak of the A ring azimuthal brightness asymmetry amplitude
  value: 130000
  units: km
  quote: 'the peak of the asymmetry amplitude near $130,000 \text{ km}$'
  kind: observation

# ---------------------------------------------------------------- Appendix A and Fig. 13
- id: gravity_update_speedup
  section: A
  quantity: speed-up from updating self-gravity less often than every RK4 step
  value: 100
  units: '1'
  quote: 'speeding up the code even by a factor of ~ 100'
  kind: result
- id: wake_gravity_dt_sufficient
  section: A
  quantity: gravity update interval already sufficient for wake formation (Salo 1995)
  value: 0.005
  units: orbits
  quote: 'gravity update intervals $\Delta T \sim 0.005$ orbital periods already yield a sufficient accuracy'
  kind: result
- id: const_gravity_instability_timescale_exponent
  section: A
  quantity: exponent of Delta T in the timescale of the rotational instability with constant forces (timescale ~ 1/Delta T)
  value: -1
  units: '1'
  quote: 'The timescale of this instability is inversely proportional to ΔT'
  kind: result
- id: linear_gravity_secular_error_exponent
  section: A
  quantity: exponent of Delta T in the remaining secular energy error with the linear force expansion
  value: 3
  units: '1'
  quote: 'the remaining secular energy input terms being proportional to ΔT^3'
  kind: formula
- id: const_gravity_retrograde_spin
  section: A
  quantity: spin omega_z/Omega of the artificial retrograde final state with constant forces
  value: [-2, -1]
  units: '1'
  quote: 'with $w_z \sim -(1-2)\Omega$'
  kind: result
  note: the retrograde aggregate is droplet-shaped, not ellipsoidal
- id: fig13_distance
  figure: Fig. 13
  quantity: distance of the gravity-method comparison runs (standard case with k_f = 0.1)
  value: 140000
  units: km
  quote: 'The simulations correspond to the standard case for $a = 140,000$ km, except that friction is included, $k_f = 0.1$.'
  kind: parameter
- id: fig13_k_f
  figure: Fig. 13
  quantity: friction coefficient of the gravity-method comparison runs
  value: 0.1
  units: '1'
  quote: 'The simulations correspond to the standard case for $a = 140,000$ km, except that friction is included, $k_f = 0.1$.'
  kind: parameter
- id: fig13_aggregate_formation_time
  figure: Fig. 13
  quantity: time in which practically all particles collect into a single aggregate
  value: [10, 100]
  units: orbits
  quote: 'practically all simulation particles collect into a single aggregate during the first tens of orbital periods'
  kind: result
  note: '"the first tens of orbital periods" read as 10-100 orbits; the caption gives no exact time'
- id: fig13_const_dt_values
  figure: Fig. 13
  quantity: Delta T of the constant-force runs
  value: [0.001, 0.005]
  units: orbits
  quote: 'In the case of using constant forces, results for $\Delta T = 0.001$ and 0.005 are compared'
  kind: parameter
  note: 'outcome with constant forces: the aggregate first rapidly approaches nearly synchronous rotation, with large growing oscillations, and finally settles in retrograde rotation (see const_gravity_retrograde_spin); no onset time is stated in the text'
- id: fig13_const_instability_timescale_exponent
  figure: Fig. 13
  quantity: exponent of Delta T in the timescale of the artificial instability (roughly ~ 1/Delta T)
  value: -1
  units: '1'
  quote: 'For shorter ΔT the timescale for this artificial instability is prolonged, roughly proportional to $1/\Delta T$.'
  kind: result
- id: fig13_linear_synchronous
  figure: Fig. 13
  quantity: aggregate spin <omega_z>/Omega with the linear force expansion (synchronous rotation)
  value: 1
  units: '1'
  quote: 'when using the linear force expansion, the aggregate remains in a synchronous rotation'
  kind: result
  note: synchronous rotation means omega_z = Omega
- id: fig13_linear_dt_secular
  figure: Fig. 13
  quantity: Delta T of the linear-expansion run that shows a small secular inaccuracy of the time-averaged spin
  value: 0.005
  units: orbits
  quote: 'a small secular inaccuracy is seen with a longer time step ($\Delta T = 0.005$'
  kind: result
- id: fig13_linear_dt_clean
  figure: Fig. 13
  quantity: Delta T of the linear-expansion run where no secular tendency is visible
  value: 0.0025
  units: orbits
  quote: 'but this tendency is not visible when $\Delta T = 0.0025$'
  kind: result
