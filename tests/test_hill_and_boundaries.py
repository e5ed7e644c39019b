"""Hill's equations and the shearing box: free epicycles against the analytic solution of eqs. (7)-(9),
boundary crossings against the image rule, forces on pairs across the sheared boundary against the same
pair mid-box, and the contact neighbour list against an independent all-pairs NumPy computation.

Conventions (core/box.hpp): s(t) = 1.5 Omega L t (mod L); a particle leaving at x >= L/2 re-enters at
(x - L, y + s, vy + 1.5 Omega L), one leaving at x < -L/2 at (x + L, y - s, vy - 1.5 Omega L); y is periodic.
"""

from __future__ import annotations

import numpy as np
import pytest

import ringsim
from ringsim import Gravity, Impacts, Scene, Simulation

# ----------------------------------------------------------------------------------------------------
# Independent references


def hill_solution(state0: np.ndarray, omega: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Analytic solution of the force-free Hill's equations (7)-(9): positions and velocities (len(t), 3)."""
    x0, y0, z0, vx0, vy0, vz0 = state0
    c, s = np.cos(omega * t), np.sin(omega * t)
    drift = 6.0 * omega * x0 + 3.0 * vy0  # = 1.5 Omega x_g, x_g = 4 x0 + 2 vy0/Omega
    x = 4 * x0 + 2 * vy0 / omega + (vx0 / omega) * s - (3 * x0 + 2 * vy0 / omega) * c
    y = y0 - 2 * vx0 / omega + (2 * vx0 / omega) * c + (6 * x0 + 4 * vy0 / omega) * s - drift * t
    z = z0 * c + (vz0 / omega) * s
    vx = vx0 * c + (3 * omega * x0 + 2 * vy0) * s
    vy = -2 * vx0 * s + (6 * omega * x0 + 4 * vy0) * c - drift
    vz = -z0 * omega * s + vz0 * c
    return np.stack([x, y, z], axis=-1), np.stack([vx, vy, vz], axis=-1)


def periodic(d: np.ndarray, L: float) -> np.ndarray:
    """d reduced to [-L/2, L/2)."""
    return (d + 0.5 * L) % L - 0.5 * L


def shear_offset(omega: float, L: float, t: float) -> float:
    """s(t) = 1.5 Omega L t reduced to [-L/2, L/2), computed here independently of the core."""
    return float(periodic(np.float64(1.5 * omega * L * t), L))


def image_into_box(
    pos: np.ndarray, vel: np.ndarray, omega: float, L: float, t: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Maps unwrapped (..., 3) states into the box by the image rule: with n = floor((x + L/2)/L),
    x -> x - n L, y -> y + n s(t) (mod L), vy -> vy + n 1.5 Omega L. Returns (pos, vel, n)."""
    pos, vel = np.array(pos, dtype=float), np.array(vel, dtype=float)
    n = np.floor((pos[..., 0] + 0.5 * L) / L)
    pos[..., 0] -= n * L
    pos[..., 1] = periodic(pos[..., 1] + n * (1.5 * omega * L * np.asarray(t)), L)
    vel[..., 1] += n * 1.5 * omega * L
    return pos, vel, n


def crossings(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Zero crossings of a sampled f(t), linearly interpolated."""
    k = np.nonzero(np.sign(f[:-1]) != np.sign(f[1:]))[0]
    return t[k] - f[k] * (t[k + 1] - t[k]) / (f[k + 1] - f[k])


def free_scene(frame: str = "hill") -> Scene:
    """Two r = 1 m particles, gravity off, the standard step (omega0/Omega = 400, 50 steps per impact);
    L = 250.7 m."""
    return Scene(n_particles=2, tau=1e-4, frame=frame, gravity=Gravity(law="none"))


def record(sim: Simulation, chunks: int, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times (chunks + 1,), positions and velocities (chunks + 1, N, 3), the initial state first."""
    t, p, v = [sim.time], [sim.positions.copy()], [sim.velocities.copy()]
    for _ in range(chunks):
        sim.advance(steps)
        t.append(sim.time)
        p.append(sim.positions.copy())
        v.append(sim.velocities.copy())
    return np.array(t), np.array(p), np.array(v)


# ----------------------------------------------------------------------------------------------------
# 1. Free epicycles

ORBITS = 10
SAMPLES_PER_ORBIT = 400  # every 100 steps (40 000 steps per orbit)


@pytest.fixture(scope="module")
def epicycles():
    """Two free particles on epicycles about x_g = +20 m and -20 m (amplitudes 6.4 m and 9.2 m, never
    nearer than 22 m, far inside |x| < L/2 = 125 m), with vertical oscillations, run for 10 orbits."""
    scene = free_scene()
    om = scene.derived["Omega"]
    x_g = np.array([20.0, -20.0])
    pos = np.array([[25.0, -40.0, 2.0], [-27.0, 60.0, -1.5]])
    vy = 0.5 * om * (x_g - 4.0 * pos[:, 0])  # puts the guiding centres at x_g
    vel = np.array([[4.0 * om, vy[0], 2.0 * om], [6.0 * om, vy[1], -1.0 * om]])
    sim = Simulation(scene, positions=pos, velocities=vel, radii=[1.0, 1.0])
    steps = sim.derived["steps_per_orbit"] // SAMPLES_PER_ORBIT
    t, p, v = record(sim, ORBITS * SAMPLES_PER_ORBIT, steps)
    return {
        "sim": sim,
        "om": om,
        "L": sim.derived["L"],
        "x_g": x_g,
        "pos": pos,
        "vel": vel,
        "t": t,
        "p": p,
        "v": v,
    }


def test_free_epicycle_follows_hill_solution(epicycles):
    """RK4 at the standard step follows the analytic epicycle (7)-(9) for 10 orbits to 1e-8 of the
    epicycle amplitude (positions, y modulo L) and of Omega times it (velocities)."""
    e = epicycles
    om, L = e["om"], e["L"]
    assert e["sim"].counters["impacts"] == 0
    assert e["sim"].step == ORBITS * e["sim"].derived["steps_per_orbit"]
    for i in range(2):
        ref_p, ref_v = hill_solution(np.r_[e["pos"][i], e["vel"][i]], om, e["t"])
        amplitude = np.hypot(e["vel"][i, 0] / om, e["x_g"][i] - e["pos"][i, 0])
        dp = e["p"][:, i] - ref_p
        dp[:, 1] = periodic(dp[:, 1], L)
        dv = e["v"][:, i] - ref_v
        # RK4 truncation: (Omega dt)^5/120 per step with Omega dt = 2 pi/40000 -> ~3e-16 after 4e5 steps; the
        # error is round-off, at most ~N eps ~ 4e-11 of the amplitude even if fully systematic (measured
        # ~5e-11 in y, which also collects the along-track phase). 1e-8 is the required standard.
        assert np.abs(dp).max() <= 1e-8 * amplitude
        assert np.abs(dv).max() <= 1e-8 * om * amplitude
        # the particle must really have moved: the test sees several wraps in y and full epicycles
        assert np.ptp(ref_p[:, 0]) > 1.9 * amplitude


def test_free_epicycle_frequencies_and_guiding_centre_drift(epicycles):
    """Measured from the trajectory alone: the epicyclic and vertical frequencies equal Omega and the
    guiding centre drifts along y at -1.5 Omega x_g (x_g measured as the orbit-averaged x)."""
    e = epicycles
    om, L, t = e["om"], e["L"], e["t"]
    n_avg = ORBITS * SAMPLES_PER_ORBIT  # uniform samples over whole orbits average a sinusoid out exactly
    for i in range(2):
        x, y, z = e["p"][:, i, 0], e["p"][:, i, 1], e["p"][:, i, 2]
        x_g = x[:n_avg].mean()
        # x_g = 4 x0 + 2 vy0/Omega; averaging error is round-off only (measured 2e-13 relative)
        assert x_g == pytest.approx(e["x_g"][i], rel=1e-10)
        # half-periods from zero crossings, fitted over all crossings of the 10 orbits; the linear
        # interpolation error (samples 0.016 rad apart) cancels between up and down crossings: 1e-14 measured.
        for f in (x - x_g, z):
            tc = crossings(t, f)
            assert len(tc) == 2 * ORBITS
            half_period = np.polyfit(np.arange(len(tc)), tc, 1)[0]
            assert np.pi / half_period == pytest.approx(om, rel=1e-9)
        # along-track drift: unwrapped y at whole orbits (the epicycle is then at the same phase)
        y_orbits = np.unwrap(y, period=L)[::SAMPLES_PER_ORBIT]
        rate = np.polyfit(t[::SAMPLES_PER_ORBIT], y_orbits, 1)[0]
        assert abs(y_orbits[-1] - y_orbits[0]) > L  # the drift wraps y several times
        assert rate == pytest.approx(-1.5 * om * x_g, rel=1e-9)


def test_inertial_frame_is_uniform_motion():
    """In frame="inertial" free particles move on straight lines in a plain periodic box: velocities
    stay exactly constant and positions follow r0 + v t (mod L) over 10 orbits to round-off."""
    scene = free_scene("inertial")
    L = scene.derived["L"]
    # both move along the direction (2, 1): in the periodic box such lines repeat every L/2 in intercept,
    # so lines offset by L/4 in y stay 0.22 L = 56 m apart and the particles never meet.
    u = np.array([2.0, 1.0, 0.0]) / np.sqrt(5.0)
    pos = np.array([[10.0, 5.0, 0.0], [10.0, 5.0 + L / 4, 3.0]])
    vel = np.array([3e-3 * u + [0, 0, 1e-6], -1.7e-3 * u + [0, 0, -2e-6]])
    sim = Simulation(scene, positions=pos, velocities=vel, radii=[1.0, 1.0])
    t, p, v = record(sim, 400, sim.derived["steps_per_orbit"] // 40)
    ref = pos[None] + vel[None] * t[:, None, None]
    d = p - ref
    d[..., :2] = periodic(d[..., :2], L)
    assert sim.counters["impacts"] == 0
    assert np.abs(ref[..., :2]).max() > 4 * L  # several wraps in x and y
    # zero acceleration: RK4 adds (h/6)(0 + 0 + 0 + 0) to the velocity, exactly nothing
    assert np.array_equal(v, np.broadcast_to(vel, v.shape))
    # each step rounds x + h v to the grid of |x| < L/2: at most ulp(L/2)/2, and for a fixed increment in a
    # fixed binade the same every step, so the bound is N ulp(L/2)/2 = 1.1e-11 L for N = 4e5 (measured
    # 3.3e-12 L); any spurious acceleration would give an error growing as t^2.
    bound = sim.step * 0.5 * np.spacing(L / 2)
    assert np.abs(d).max() <= bound
    assert np.abs(d).max() <= 1.2e-11 * L


# ----------------------------------------------------------------------------------------------------
# 2. Boundary crossings


def test_boundary_crossing_follows_image_rule():
    """Particles whose epicycles cross x = +L/2 (and, for the other, x = -L/2 first) re-enter as the image of
    the analytic unwrapped solution: x -/+ L, y +/- s(t) (mod L), vy +/- 1.5 Omega L, to 1e-8 of the
    amplitude, at every step of the first orbit and every 100 steps of the second; the jumps of the wrapping
    steps equal L, s(t) and 1.5 Omega L beyond the smooth change."""
    scene = free_scene()
    om, L = scene.derived["Omega"], scene.derived["L"]
    h = 0.5 * L
    # guiding centres L/2 - 2.5 m and -L/2 - 2.2 m (= L/2 - 2.2 m mod L; nearly the same drift, so the
    # particles, started L/2 apart in y, stay >100 m apart); amplitudes 3.9 m and 4.9 m
    x_g = np.array([h - 2.5, -h - 2.2])
    pos = np.array([[h - 1.3, 10.0, 1.0], [-h + 1.7, 10.0 - h, -0.5]])
    vy = 0.5 * om * (x_g - 4.0 * pos[:, 0])
    vel = np.array([[3.7 * om, vy[0], 0.5 * om], [-2.9 * om, vy[1], om]])
    sim = Simulation(scene, positions=pos, velocities=vel, radii=[1.0, 1.0])
    spo = sim.derived["steps_per_orbit"]
    t1, p1, v1 = record(sim, spo, 1)
    t2, p2, v2 = record(sim, SAMPLES_PER_ORBIT, spo // SAMPLES_PER_ORBIT)
    t, p, v = np.r_[t1, t2[1:]], np.r_[p1, p2[1:]], np.r_[v1, v2[1:]]
    assert sim.counters["impacts"] == 0
    shear_v = 1.5 * om * L
    for i in range(2):
        amplitude = np.hypot(vel[i, 0] / om, x_g[i] - pos[i, 0])
        raw_p, raw_v = hill_solution(np.r_[pos[i], vel[i]], om, t)
        ref_p, ref_v, n = image_into_box(raw_p, raw_v, om, L, t)
        # where the analytic x is within 1e-7 m of the edge, round-off may put the core's particle either side
        edge = (raw_p[:, 0] + h) % L
        clear = np.minimum(edge, L - edge) > 1e-7
        dp = p[:, i] - ref_p
        dp[:, 1] = periodic(dp[:, 1], L)
        # pure Hill motion with exact image maps (x - L is exact for |x| ~ L/2, Sterbenz); round-off at
        # |x| ~ L/2 over 8e4 steps, measured 6e-11 m = 1.6e-11 of the amplitude
        assert np.abs(dp[clear]).max() <= 1e-8 * amplitude
        assert np.abs((v[:, i] - ref_v)[clear]).max() <= 1e-8 * om * amplitude
        # particle 0 leaves at +L/2 first (n: 0 -> 1), particle 1 at -L/2 first (n: 0 -> -1); both come back
        assert n[0] == 0 and set(np.unique(n)) == ({0.0, 1.0} if i == 0 else {-1.0, 0.0})
        # the jumps at the wrapping steps of the first orbit, one step apart
        k = np.nonzero(np.diff(n[: spo + 1]) != 0)[0]
        assert len(k) == 2 and np.all(clear[k]) and np.all(clear[k + 1])
        for j in k:
            dn = n[j + 1] - n[j]
            # the smooth change over the step of the representation held before it (image n[j] moves along
            # y faster by n[j] 1.5 Omega L), after which the wrap adds dn s(t) to y and dn 1.5 Omega L to vy
            smooth_p, smooth_v = raw_p[j + 1] - raw_p[j], raw_v[j + 1] - raw_v[j]
            smooth_p[1] += n[j] * shear_v * (t[j + 1] - t[j])
            jump_x = p[j + 1, i, 0] - p[j, i, 0] - smooth_p[0]
            jump_y = periodic(p[j + 1, i, 1] - p[j, i, 1] - smooth_p[1] - dn * shear_offset(om, L, t[j + 1]), L)
            jump_vy = v[j + 1, i, 1] - v[j, i, 1] - smooth_v[1]
            assert jump_x == pytest.approx(-dn * L, abs=1e-9 * amplitude)
            assert abs(jump_y) <= 1e-9 * amplitude
            assert jump_vy == pytest.approx(dn * shear_v, rel=1e-9)


# ----------------------------------------------------------------------------------------------------
# 3. Pairs across the boundary

EPS_N = 0.5
OVERLAP = 1e-3  # m
PAIR_DIRECTION = np.array([0.8, 0.36, 0.1]) / np.linalg.norm([0.8, 0.36, 0.1])  # from A to B
PAIR_DV = np.array([-1e-4, 1e-5, 2e-6])  # m/s, v_B - v_A: approaching, so the damping term adds
V_A = np.array([1e-4, -2e-4, 3e-5])  # m/s


def pair_scene() -> Scene:
    """Two r = 1 m particles in a box of L = 100 m, gravity on (D_clump = 3.0 m < r_grav = 30 m < L/2,
    eq. 11), constant restitution so that gamma does not depend on when a contact is first met."""
    return Scene(
        n_particles=2,
        tau=2.0 * np.pi / 100.0**2,
        gravity=Gravity(r_grav=30.0),
        impacts=Impacts(restitution="constant", eps_n=EPS_N),
    )


# unwrapped position of A; B = A + (2 - OVERLAP) PAIR_DIRECTION (1.81 m along x, 0.82 m along y)
PLACEMENTS = {
    "mid": (3.1, -7.2, 0.4),
    "x+": (50.0 - 0.5, 11.3, 0.4),  # B beyond x = +L/2
    "x-": (-50.0 - 0.5, -31.3, 0.4),  # A beyond x = -L/2
    "y": (3.1, 50.0 - 0.3, 0.4),  # B beyond y = +L/2
    "corner": (50.0 - 0.5, 50.0 - 0.3, 0.4),  # B beyond both
}


def placed_pair(where: str, omega: float, L: float, t: float) -> tuple[np.ndarray, np.ndarray]:
    a = np.array(PLACEMENTS[where])
    pos = np.array([a, a + (2.0 - OVERLAP) * PAIR_DIRECTION])
    vel = np.array([V_A, V_A + PAIR_DV])
    pos, vel, _ = image_into_box(pos, vel, omega, L, t)
    return pos, vel


def test_straddling_pair_feels_the_mid_box_forces():
    """An overlapping, approaching pair placed across x = +L/2, x = -L/2, y = L/2 or a corner (the partner
    given as its sheared image for the current time, s(t) from 0 to just below +L/2 and just above -L/2)
    gets the same gravity and contact accelerations as the same pair mid-box; the mid-box values match the
    analytic ones (spring-dashpot with gamma from eps_n; linear gravity inside contact)."""
    scene = pair_scene()
    sim = Simulation(scene, positions=[[-20.0, 0.0, 0.0], [20.0, 0.0, 0.0]], velocities=np.zeros((2, 3)), radii=[1, 1])
    far_pos, far_vel = sim.positions.copy(), sim.velocities.copy()
    d = sim.derived
    om, L, dt, omega0 = d["Omega"], d["L"], d["dt"], d["omega0"]
    assert L == pytest.approx(100.0, rel=1e-12)
    k_half = int(0.5 * L / (1.5 * om * L) / dt)  # last step with s < L/2
    steps = [0, 700, 1000, k_half, k_half + 1, 3000, 4300]
    offsets = []

    # analytic mid-box forces on A (B gets minus these: equal masses)
    m = sim.masses[0]
    reduced = 0.5 * m
    gamma = ringsim.damping_for_restitution(EPS_N) * omega0
    xi_dot = -PAIR_DV @ PAIR_DIRECTION  # > 0: approaching
    f_n = reduced * (omega0**2 * OVERLAP + 2.0 * gamma * xi_dot)
    assert 2.0 * gamma * xi_dot > 0.5 * omega0**2 * OVERLAP  # the damping term matters
    contact_ref = -(f_n / m) * PAIR_DIRECTION
    gravity_ref = ringsim.G * m * (2.0 - OVERLAP) / 2.0**3 * PAIR_DIRECTION  # G m_B r/R^3 toward B

    def probe(**terms):
        return sim.probe_acceleration(frame=False, **terms)[0].copy()

    done = 0
    for k in steps:
        sim.set_state(far_pos, far_vel)
        sim.advance(k - done)
        done = k
        far_pos, far_vel = sim.positions.copy(), sim.velocities.copy()
        s = shear_offset(om, L, sim.time)
        offsets.append(s / L)
        results = {}
        for where in PLACEMENTS:
            sim.set_state(*placed_pair(where, om, L, sim.time))
            results[where] = (
                probe(gravity=True, contacts=False),
                probe(gravity=False, contacts=True),
                probe(gravity=True, contacts=True),
            )
        grav, cont, both = results["mid"]
        # Tolerances. Gravity: the separation is recovered from coordinates of size <= L/2 with a few
        # roundings, ~ulp(L/2)/r ~ 1e-14 relative (measured 8e-15). Contacts: F ~ omega0^2 xi, with
        # xi = 1e-3 m the difference of |r| and 2 m, so one ulp(L/2) = 7e-15 m of position round-off is
        # 7e-12 of F (measured 5.8e-12): allow 4 ulp(L/2)/xi = 2.8e-11.
        tol_g = 1e-12
        tol_c = 4.0 * np.spacing(0.5 * L) / OVERLAP
        assert grav[0] == pytest.approx(gravity_ref, rel=tol_g)
        assert cont[0] == pytest.approx(contact_ref, rel=4.0 * np.spacing(10.0) / OVERLAP)
        assert grav[1] == pytest.approx(-grav[0], rel=1e-14) and cont[1] == pytest.approx(-cont[0], rel=1e-14)
        for where, (g, c, b) in results.items():
            assert np.abs(g - grav).max() <= tol_g * np.abs(grav).max(), (k, where)
            assert np.abs(c - cont).max() <= tol_c * np.abs(cont).max(), (k, where)
            assert np.abs(b - both).max() <= tol_c * np.abs(both).max(), (k, where)
    # the offsets covered: 0, both sides of the jump at s = L/2 and a range in between
    assert offsets[0] == 0.0
    assert 0.499 < offsets[steps.index(k_half)] < 0.5
    assert -0.5 <= offsets[steps.index(k_half + 1)] < -0.499
    assert np.ptp(offsets) > 0.99


def test_contact_through_the_wrap_is_continuous_and_matches_mid_box():
    """A pair colliding while one partner crosses x = +L/2 (wrapped mid-contact) feels a contact force that
    evolves smoothly through the wrap and keeps the relative motion of the same pair run mid-box: relative
    position, velocity and the per-step contact force agree at every step."""
    scene = pair_scene()
    d = scene.derived
    om, L, dt = d["Omega"], d["L"], d["dt"]
    h = 0.5 * L
    gap, v_n, u = 1e-3, 1e-4, 2e-3  # m, m/s approach speed, m/s common outward drift
    direction = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)  # from A to B
    x_a = h - (2.0 + gap) * direction[0] - 30 * u * dt  # B reaches x = L/2 after ~30 steps

    def run(shift: float) -> dict[str, np.ndarray]:
        a = np.array([x_a - shift, 5.0, 0.0])
        pos = np.array([a, a + (2.0 + gap) * direction])
        vel = np.array([[u, -1.5 * om * x_a, 0.0]] * 2) + np.outer([0.5, -0.5], v_n * direction)
        sim = Simulation(scene, positions=pos, velocities=vel, radii=[1.0, 1.0])
        out = {"force": [], "rel_pos": [], "rel_vel": [], "x_b": []}
        for _ in range(120):
            sim.advance(1)
            out["force"].append(sim.probe_acceleration(frame=False, gravity=False, contacts=True)[0][0].copy())
            p, v = sim.positions, sim.velocities
            # B seen from A through the nearest image (independent of the core's nearest())
            r, w = p[1] - p[0], v[1] - v[0]
            n = np.round(r[0] / L)
            r[0] -= n * L
            r[1] = periodic(r[1] + n * shear_offset(om, L, sim.time), L)
            w[1] += n * 1.5 * om * L
            out["rel_pos"].append(r)
            out["rel_vel"].append(w)
            out["x_b"].append(p[1, 0])
        assert sim.counters["impacts"] == 1
        return {k: np.array(val) for k, val in out.items()}

    wrap, mid = run(0.0), run(h)
    k_wrap = np.nonzero(np.diff(wrap["x_b"]) < -h)[0]
    assert len(k_wrap) == 1 and np.all(np.abs(np.diff(mid["x_b"])) < 1.0)
    k_wrap = int(k_wrap[0]) + 1  # first record with B wrapped
    touching = np.nonzero(np.linalg.norm(mid["force"], axis=1) > 0)[0]
    assert touching[0] + 10 < k_wrap < touching[-1] - 10  # wrapped well inside the contact
    f_max = np.abs(mid["force"]).max()
    xi_scale = f_max / d["omega0"] ** 2  # overlap scale, ~1e-3 m
    # The runs differ only in the rounding of absolute coordinates (~ulp(L/2) = 7e-15 m per step over ~100
    # steps): measured 6e-14 m in relative position (1e-10 of xi), 2e-12 v_n in velocity and 1e-11 f_max in
    # force. 1e-9 allows the round-off to grow 10x and still resolves any missed or mis-shifted image.
    assert np.abs(wrap["rel_pos"] - mid["rel_pos"]).max() <= 1e-9 * xi_scale
    assert np.abs(wrap["rel_vel"] - mid["rel_vel"]).max() <= 1e-9 * v_n
    assert np.abs(wrap["force"] - mid["force"]).max() <= 1e-9 * f_max
    # smoothness through the wrap: a jump J in the force would show as second differences of size J around
    # k_wrap; they must stay within the range of the neighbouring ones (smooth impact, 50 steps per pi/omega0)
    d2 = np.linalg.norm(np.diff(wrap["force"], 2, axis=0), axis=1)
    at_wrap = d2[k_wrap - 2 : k_wrap + 1].max()
    around = np.r_[d2[k_wrap - 6 : k_wrap - 2], d2[k_wrap + 1 : k_wrap + 5]].max()
    assert at_wrap <= 1.2 * around
    assert around < 0.02 * f_max


# ----------------------------------------------------------------------------------------------------
# 4. Neighbour list against all pairs


def all_pairs_contacts(
    pos: np.ndarray,
    vel: np.ndarray,
    radii: np.ndarray,
    masses: np.ndarray,
    s: float,
    L: float,
    shear_v: float,
    omega0: float,
    gamma: float,
) -> tuple[np.ndarray, int, int]:
    """Normal spring-dashpot accelerations over all pairs by the nearest image (x first, then y), with the
    number of touching pairs and of touching pairs seen across the x boundary."""
    n = len(radii)
    i, j = np.triu_indices(n, 1)
    r = pos[i] - pos[j]
    across = (r[:, 0] > 0.5 * L).astype(float) - (r[:, 0] < -0.5 * L)
    r[:, 0] -= across * L
    r[:, 1] += across * s
    r[:, 1] -= L * ((r[:, 1] > 0.5 * L).astype(float) - (r[:, 1] < -0.5 * L))
    reach = radii[i] + radii[j]
    touch = np.nonzero(np.einsum("ij,ij->i", r, r) < reach**2)[0]
    i, j, r, reach, across = i[touch], j[touch], r[touch], reach[touch], across[touch]
    dist = np.linalg.norm(r, axis=1)
    c = r / dist[:, None]
    w = vel[i] - vel[j]
    w[:, 1] += across * shear_v
    xi, xi_dot = reach - dist, -np.einsum("ij,ij->i", w, c)
    reduced = masses[i] * masses[j] / (masses[i] + masses[j])
    f_n = np.maximum(0.0, reduced * (omega0**2 * xi + 2.0 * gamma * xi_dot))
    acc = np.zeros_like(pos)
    np.add.at(acc, i, (f_n / masses[i])[:, None] * c)
    np.add.at(acc, j, -(f_n / masses[j])[:, None] * c)
    return acc, len(touch), int(np.count_nonzero(across))


def test_neighbour_list_misses_no_contact():
    """In the standard 500-particle scene (constant eps_n, gravity off) the contact accelerations of the
    cell/Verlet neighbour list equal an all-pairs NumPy sum over nearest images, at 100 instants of the
    second half of a 0.05-orbit run, to 1e-12 of the largest contact acceleration, contacts across the
    sheared x boundary included."""
    scene = Scene(
        a_km=130000.0,
        seed=3,
        gravity=Gravity(law="none"),
        impacts=Impacts(restitution="constant", eps_n=EPS_N),
    )
    sim = Simulation(scene)
    d = sim.derived
    om, L, omega0 = d["Omega"], d["L"], d["omega0"]
    gamma = ringsim.damping_for_restitution(EPS_N) * omega0
    total_steps = round(0.05 * d["steps_per_orbit"])
    sim.advance(total_steps // 2)
    touching = across = 0
    for _ in range(100):
        sim.advance(total_steps // 200)
        acc = sim.probe_acceleration(frame=False, gravity=False, contacts=True)[0]
        ref, n_touch, n_across = all_pairs_contacts(
            sim.positions,
            sim.velocities,
            sim.radii,
            sim.masses,
            shear_offset(om, L, sim.time),
            L,
            1.5 * om * L,
            omega0,
            gamma,
        )
        touching += n_touch
        across += n_across
        # Same formula, different pair order and image arithmetic. The round-off is omega0^2 times a few
        # ulp(L/2) = 7.1e-15 m of separation per contact, ulp(L/2)/xi relative to that contact's force: below
        # 1e-12 only for overlaps above 7 mm. So allow 1e-12 of the largest force plus an absolute floor of
        # 4 omega0^2 ulp(L/2) = 7.8e-17 m/s^2 (measured worst 5.3e-13 of the largest force, i.e. within the
        # plain 1e-12). A missed contact leaves its whole force in the difference: any overlap above ~3e-14 m
        # is caught.
        floor = 4.0 * omega0**2 * np.spacing(0.5 * L)
        assert np.abs(acc - ref).max() <= 1e-12 * np.abs(ref).max() + floor
    assert sim.step == total_steps
    assert touching > 100 and across > 0  # the check saw many contacts, some through the sheared boundary


def test_refreshing_the_fastest_particles_pairs_equals_rebuilding_the_list_every_step():
    """The list re-queries only the particles that moved most (core/neighbours.hpp). With 20 of 500 particles at
    5 mm/s among a layer at ~0.4 mm/s, most of its updates are such partial refreshes (162 against 55 full
    rebuilds, measured); a run whose list is rebuilt from scratch at every step (a restore before each step)
    follows it bit for bit over 4000 steps (0.1 orbit) in paper mode, whose forces do not depend on what the list
    holds beyond the overlapping pairs. A missed pair would leave its contact force out of the first run (checked:
    a refresh that drops the pairs it finds fails here)."""
    scene = Scene(
        a_km=130000.0,
        seed=5,
        stepping="paper",
        gravity=Gravity(law="none"),
        impacts=Impacts(restitution="constant", eps_n=EPS_N),
    )
    sim = Simulation(scene)
    vel = sim.velocities.copy()
    fast = np.arange(0, 500, 25)
    direction = np.random.default_rng(1).normal(size=(fast.size, 3))
    direction[:, 2] *= 0.1  # mostly in the plane, where the others are
    vel[fast] += 5e-3 * direction / np.linalg.norm(direction, axis=1, keepdims=True)
    sim.set_state(sim.positions, vel, sim.spins)
    rebuilt = Simulation(scene)
    rebuilt.set_state(sim.positions, vel, sim.spins)
    steps = 4000
    sim.advance(steps)
    for _ in range(steps):
        rebuilt.restore(rebuilt.checkpoint())
        rebuilt.advance(1)
    assert np.array_equal(sim.positions, rebuilt.positions)
    assert np.array_equal(sim.velocities, rebuilt.velocities)
    c = sim.counters
    assert c["neighbour_refreshes"] > 2 * c["neighbour_rebuilds"]
    assert rebuilt.counters["neighbour_rebuilds"] == steps
    assert c["impacts"] >= 150  # the fast particles met others on the way


def test_a_particle_crossing_several_boxes_in_one_step_stays_in_the_box():
    """A (physically absurd) particle that crosses the box several times within one step is wrapped by as many
    images, not one: in free space it stays on its straight line modulo L (to rounding of x·1e-15), inside the box,
    while a naive single-image wrap would let it leave the box for good."""
    scene = Scene(n_particles=2, frame="inertial", tau=1e-3, gravity=Gravity(law="none"))
    L, dt = scene.derived["L"], scene.derived["dt"]
    v = 7.37 * L / dt  # 7.37 boxes per step (ends 0.85 L from the start, away from the edges)
    sim = Simulation(
        scene, positions=[[0.0, 0.0, 0.0], [10.0, 10.0, 0.0]], velocities=[[v, 0, 0], [0, 0, 0]], radii=[1, 1]
    )
    sim.advance(5)
    x = sim.positions[0, 0]
    assert -L / 2 <= x < L / 2
    expected = (v * 5 * dt + L / 2) % L - L / 2
    assert abs(x - expected) <= 1e-12 * v * 5 * dt
