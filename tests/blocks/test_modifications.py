"""Robust modifications of the adaptive law, against their formulas.

The formulas are written out here in K1/K2 form (not the stacked form
the package uses), and the closed-form solutions of the gain ODEs are
derived by hand in the comments.
"""

import warnings

import control as ct
import numpy as np
import pytest
import scipy.linalg

import mrac_control as mc
from mrac_control.blocks import modifications as mods
from mrac_control import twr
from mrac_control.blocks.gain_packing import unpack_gains


def random_problem(rng, n, m, p):
    B = rng.normal(size=(n, m))
    M = rng.normal(size=(n, n))
    P = M @ M.T + np.eye(n)
    G = rng.normal(size=(n, n))
    gx = G @ G.T + 0.5 * np.eye(n)
    H = rng.normal(size=(p, p))
    gr = H @ H.T + 0.5 * np.eye(p)
    return B, P, gx, gr


def random_point(rng, n, m, p, scale=1.0):
    K1, K2 = scale * rng.normal(size=(m, n)), scale * rng.normal(size=(m, p))
    x, xm, r = rng.normal(size=n), rng.normal(size=n), rng.normal(size=p)
    return K1, K2, x, xm, r


def law_rate(law, K1, K2, x, xm, r):
    """(K1', K2') of a law block at a point, unpacked."""
    m, n = K1.shape
    dz = law.dynamics(0.0, np.concatenate([K1.ravel(), K2.ravel()]),
                      np.concatenate([x, xm, r]))
    return dz[:m * n].reshape(K1.shape), dz[m * n:].reshape(K2.shape)


def plain_rate(B, P, gx, gr, K1, K2, x, xm, r):
    """Eqs. 39 and 41: K1' = B+ P e x^T Gx, K2' = -B+ P e r^T Gr."""
    s = np.linalg.inv(B.T @ B) @ B.T @ P @ (x - xm)
    return np.outer(s, x) @ gx, -np.outer(s, r) @ gr, s


SIZES = [(3, 2, 3), (1, 1, 1), (4, 2, 1)]


@pytest.mark.parametrize("n, m, p", SIZES)
def test_sigma_modification_matches_formula(rng, n, m, p):
    B, P, gx, gr = random_problem(rng, n, m, p)
    sigma = 0.37
    law = mc.adaptive_law(B, P, K2_0=np.zeros((m, p)), gamma_x=gx,
                          gamma_r=gr, modification=mc.sigma_modification(sigma))
    for _ in range(5):
        K1, K2, x, xm, r = random_point(rng, n, m, p)
        d1, d2, _ = plain_rate(B, P, gx, gr, K1, K2, x, xm, r)
        got1, got2 = law_rate(law, K1, K2, x, xm, r)
        np.testing.assert_allclose(got1, d1 - sigma * K1 @ gx, atol=1e-12)
        np.testing.assert_allclose(got2, d2 - sigma * K2 @ gr, atol=1e-12)


@pytest.mark.parametrize("n, m, p", SIZES)
def test_e_modification_matches_formula(rng, n, m, p):
    B, P, gx, gr = random_problem(rng, n, m, p)
    sigma = 0.8
    law = mc.adaptive_law(B, P, K2_0=np.zeros((m, p)), gamma_x=gx,
                          gamma_r=gr, modification=mc.e_modification(sigma))
    for _ in range(5):
        K1, K2, x, xm, r = random_point(rng, n, m, p)
        d1, d2, s = plain_rate(B, P, gx, gr, K1, K2, x, xm, r)
        leak = sigma * np.sqrt(np.sum(s ** 2))
        got1, got2 = law_rate(law, K1, K2, x, xm, r)
        np.testing.assert_allclose(got1, d1 - leak * K1 @ gx, atol=1e-12)
        np.testing.assert_allclose(got2, d2 - leak * K2 @ gr, atol=1e-12)


@pytest.mark.parametrize("n, m, p", SIZES)
def test_dead_zone_matches_formula_inside_and_outside(rng, n, m, p):
    B, P, gx, gr = random_problem(rng, n, m, p)
    for _ in range(8):
        K1, K2, x, xm, r = random_point(rng, n, m, p)
        size = np.sqrt(np.sum((x - xm) ** 2))
        d1, d2, _ = plain_rate(B, P, gx, gr, K1, K2, x, xm, r)
        for width in (0.5 * size, 2.0 * size):
            law = mc.adaptive_law(B, P, K2_0=np.zeros((m, p)), gamma_x=gx,
                                  gamma_r=gr, modification=mc.dead_zone(width))
            got1, got2 = law_rate(law, K1, K2, x, xm, r)
            mu = 0.0 if size <= width else 1.0 - width / size
            np.testing.assert_allclose(got1, mu * d1, atol=1e-12)
            np.testing.assert_allclose(got2, mu * d2, atol=1e-12)


def projection_by_formula(K1, K2, s, x, r, gx, gr, bound, eps):
    """Lavretsky & Wise's Gamma-projection, row by row, written out."""
    n = K1.shape[1]
    G = scipy.linalg.block_diag(gx, gr)
    out1, out2 = np.zeros_like(K1), np.zeros_like(K2)
    for j in range(K1.shape[0]):
        th = np.concatenate([K1[j], K2[j]])
        y = s[j] * np.concatenate([x, -r])
        f = ((1 + eps) * th @ th - bound ** 2) / (eps * bound ** 2)
        df = 2 * (1 + eps) * th / (eps * bound ** 2)
        d = G @ y
        if f > 0 and df @ G @ y > 0:
            d = G @ y - G @ np.outer(df, df) @ G @ y * f / (df @ G @ df)
        out1[j], out2[j] = d[:n], d[n:]
    return out1, out2


@pytest.mark.parametrize("eps", [0.3, 3.0])    # epsilon > 1 is allowed too
@pytest.mark.parametrize("n, m, p", SIZES)
def test_projection_matches_formula_in_all_three_regions(rng, n, m, p, eps):
    B, P, gx, gr = random_problem(rng, n, m, p)
    bound = 2.0
    inner = bound / np.sqrt(1 + eps)
    law = mc.adaptive_law(B, P, K1_0=np.zeros((m, n)), K2_0=np.zeros((m, p)),
                          gamma_x=gx, gamma_r=gr, modification=mc.projection(bound, eps))
    regions = set()
    for _ in range(30):
        K1, K2, x, xm, r = random_point(rng, n, m, p)
        # put every row at a chosen radius: inside, in the layer, outside
        radius = rng.choice([0.5 * inner, 0.5 * (inner + bound), 1.2 * bound])
        for j in range(m):
            row = np.concatenate([K1[j], K2[j]])
            row *= radius / np.linalg.norm(row)
            K1[j], K2[j] = row[:n], row[n:]
        regions.add(radius)
        d1, d2, s = plain_rate(B, P, gx, gr, K1, K2, x, xm, r)
        want1, want2 = projection_by_formula(K1, K2, s, x, r, gx, gr, bound,
                                             eps)
        got1, got2 = law_rate(law, K1, K2, x, xm, r)
        np.testing.assert_allclose(got1, want1, atol=1e-12)
        np.testing.assert_allclose(got2, want2, atol=1e-12)
        if radius < inner:   # inside the inner ball: the plain law
            np.testing.assert_allclose(got1, d1, atol=1e-12)
            np.testing.assert_allclose(got2, d2, atol=1e-12)
    assert len(regions) == 3


def test_projection_is_tangent_on_the_bound_and_keeps_lyapunov_term(rng):
    """On ||theta|| = bound: theta . theta' = 0 for outward updates (f' = 0),
    and (theta - theta*)^T G^-1 theta' <= (theta - theta*)^T y."""
    n, m, p = 3, 2, 2
    B, P, gx, gr = random_problem(rng, n, m, p)
    G = scipy.linalg.block_diag(gx, gr)
    bound = 3.0
    law = mc.adaptive_law(B, P, K1_0=np.zeros((m, n)), K2_0=np.zeros((m, p)),
                          gamma_x=gx, gamma_r=gr, modification=mc.projection(bound))
    outward = 0
    for _ in range(40):
        K1, K2, x, xm, r = random_point(rng, n, m, p)
        theta = np.hstack([K1, K2])
        theta *= bound / np.linalg.norm(theta, axis=1, keepdims=True)
        K1, K2 = theta[:, :n], theta[:, n:]
        _, _, s = plain_rate(B, P, gx, gr, K1, K2, x, xm, r)
        got = np.hstack(law_rate(law, K1, K2, x, xm, r))
        star = 0.5 * rng.normal(size=n + p)
        star *= 0.9 / np.sqrt(1.1) * bound / np.linalg.norm(star)
        for j in range(m):
            y = s[j] * np.concatenate([x, -r])
            if theta[j] @ G @ y > 0:
                outward += 1
                assert abs(theta[j] @ got[j]) < 1e-9 * bound * np.abs(got[j]).max()
            lhs = (theta[j] - star) @ np.linalg.solve(G, got[j])
            assert lhs <= (theta[j] - star) @ y + 1e-9
    assert outward > 10


def test_modification_off_is_the_paper_law(rng):
    n, m, p = 3, 2, 3
    B, P, gx, gr = random_problem(rng, n, m, p)
    plain = mc.adaptive_law(B, P, gamma_x=gx, gamma_r=gr)
    off = mc.adaptive_law(B, P, gamma_x=gx, gamma_r=gr, modification=None)
    assert plain.params["modification"] is None and off.params["modification"] is None
    BpP = np.linalg.solve(B.T @ B, B.T) @ P
    for _ in range(10):
        K1, K2, x, xm, r = random_point(rng, n, m, p)
        gains = np.concatenate([K1.ravel(), K2.ravel()])
        signals = np.concatenate([x, xm, r])
        # the paper's law; the kernel sums in its own order, so equal to
        # round-off, and the two blocks run the same code: bit for bit
        s = BpP @ (x - xm)
        paper = np.concatenate([np.outer(s, x @ gx).ravel(),
                                -np.outer(s, r @ gr).ravel()])
        np.testing.assert_allclose(plain.dynamics(0.0, gains, signals), paper,
                                   rtol=1e-13, atol=1e-13)
        assert np.array_equal(off.dynamics(0.0, gains, signals),
                              plain.dynamics(0.0, gains, signals))
        assert np.array_equal(off.output(0.0, gains, signals),
                              plain.output(0.0, gains, signals))


@pytest.mark.parametrize("modification", [
    mods.sigma_modification(0.0), mods.e_modification(0.0),
    mods.dead_zone(0.0), mods.projection(1e6)])
def test_degenerate_parameters_give_the_plain_law(rng, modification):
    n, m, p = 3, 2, 2
    B, P, gx, gr = random_problem(rng, n, m, p)
    plain = mc.adaptive_law(B, P, K2_0=np.zeros((m, p)), gamma_x=gx,
                            gamma_r=gr)
    law = mc.adaptive_law(B, P, K2_0=np.zeros((m, p)), gamma_x=gx,
                          gamma_r=gr, modification=modification)
    for _ in range(5):
        K1, K2, x, xm, r = random_point(rng, n, m, p)
        for a, b in zip(law_rate(law, K1, K2, x, xm, r),
                        law_rate(plain, K1, K2, x, xm, r)):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


def test_a_modification_is_one_object():
    B, P = np.eye(2), np.eye(2)
    law = mc.adaptive_law(B, P, K2_0=[[0.0], [0.0]],
                          modification=mc.projection(4.0, 0.2))
    assert law.params["modification"] == mods.Projection(4.0, 0.2)
    assert law.params["modification"].params == {"bound": 4.0, "epsilon": 0.2}
    # a name alone has no parameters: refused, saying which factory to call
    with pytest.raises(TypeError, match=r"^modification: .*not the name "
                       r"'deadzone'; pass mc\.dead_zone\(\.\.\.\)"):
        mc.adaptive_law(B, P, modification="deadzone")


@pytest.mark.parametrize("key, value, instead", [
    ("sigma", 0.1, r"mc\.sigma_modification\(sigma\) \(or mc\.e_modification"),
    ("bound", 5.0, r"mc\.projection\(bound\)"),
    ("epsilon", 0.1, r"mc\.projection\(bound, epsilon\)"),
    ("width", 0.2, r"mc\.dead_zone\(width\)"),
    ("sigma", None, r"mc\.sigma_modification")])
def test_a_removed_keyword_says_what_to_pass(key, value, instead):
    with pytest.raises(TypeError, match=rf"^{key}: not a keyword of "
                       rf"adaptive_law; .*pass modification={instead}"):
        mc.adaptive_law(np.eye(2), np.eye(2), **{key: value})
    with pytest.raises(TypeError, match=rf"^law_options: '{key}' is not a "
                       rf"keyword of adaptive_law; .*{instead}"):
        twr.paper_scenario().replace(law_options={key: value})


def law_alone_response(law, x, xm, r, horizon, K1_0, K2_0):
    """Simulate the law block with constant inputs."""
    t = np.linspace(0.0, horizon, 201)
    U = np.outer(np.concatenate([x, xm, r]), np.ones_like(t))
    return t, ct.input_output_response(
        law, t, U, np.concatenate([np.ravel(K1_0), np.ravel(K2_0)]),
        solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})


def test_sigma_gains_follow_the_closed_form_solution(rng):
    """Constant inputs: K' = (s phi^T - sigma K) G is linear with constant
    forcing, so K(t) = K_inf + (K0 - K_inf) expm(-sigma G t), with
    K_inf = s phi^T / sigma."""
    n, m, p = 2, 1, 1
    B, P, gx, gr = random_problem(rng, n, m, p)
    K1_0, K2_0, x, xm, r = random_point(rng, n, m, p)
    sigma = 0.7
    law = mc.adaptive_law(B, P, K1_0=K1_0, K2_0=K2_0, gamma_x=gx,
                          gamma_r=gr, modification=mc.sigma_modification(sigma))
    t, resp = law_alone_response(law, x, xm, r, 5.0, K1_0, K2_0)
    s = np.linalg.solve(B.T @ B, B.T @ P @ (x - xm))
    for k in (50, 120, 200):
        K1_inf, K2_inf = np.outer(s, x) / sigma, -np.outer(s, r) / sigma
        K1 = K1_inf + (K1_0 - K1_inf) @ scipy.linalg.expm(-sigma * gx * t[k])
        K2 = K2_inf + (K2_0 - K2_inf) @ scipy.linalg.expm(-sigma * gr * t[k])
        K1_sim, K2_sim = unpack_gains(resp.states[:, k], m, n, p)
        np.testing.assert_allclose(K1_sim, K1, rtol=1e-7, atol=1e-8)
        np.testing.assert_allclose(K2_sim, K2, rtol=1e-7, atol=1e-8)


def test_projection_stops_at_the_bound_and_aligns_with_the_update():
    """Constant outward update y (Gamma = I): the row grows along y, is
    held on ||theta|| = bound and turns to bound * y/|y|, the only
    equilibrium on the sphere."""
    B, P = np.eye(2), np.eye(2)
    x, xm, r = np.array([1.0, 0.5]), np.array([0.0, 0.0]), np.array([0.3])
    bound = 2.0
    law = mc.adaptive_law(B, P, K1_0=np.zeros((2, 2)), K2_0=np.zeros((2, 1)),
                          modification=mc.projection(bound))
    t, resp = law_alone_response(law, x, xm, r, 20.0, np.zeros((2, 2)),
                                 np.zeros((2, 1)))
    K1, K2 = unpack_gains(resp.states, 2, 2, 1)
    theta = np.concatenate([K1, K2], axis=1)         # (2, 3, time)
    norms = np.linalg.norm(theta, axis=1)
    assert norms.max() <= bound * (1 + 1e-6)
    s = x - xm
    y = np.concatenate([x, -r])
    for j in range(2):
        np.testing.assert_allclose(theta[j, :, -1],
                                   bound * np.sign(s[j]) * y / np.linalg.norm(y),
                                   atol=1e-4)


def test_e_modification_and_dead_zone_freeze_gains_without_error(rng):
    """e = 0 (e-mod) or ||e|| < d (dead zone): the gains do not move."""
    n, m, p = 2, 1, 1
    B, P, gx, gr = random_problem(rng, n, m, p)
    K1_0, K2_0, x, _, r = random_point(rng, n, m, p)
    for modification, xm in [
            (mods.e_modification(2.0), x),
            (mods.dead_zone(1.0), x + 0.5 / np.sqrt(n))]:
        law = mc.adaptive_law(B, P, K1_0=K1_0, K2_0=K2_0, gamma_x=gx,
                              gamma_r=gr, modification=modification)
        _, resp = law_alone_response(law, x, xm, r, 3.0, K1_0, K2_0)
        np.testing.assert_allclose(resp.states[:, -1], resp.states[:, 0],
                                   atol=1e-12)


def test_scenario_law_options_reach_the_twr_law():
    scenario = twr.paper_scenario().replace(
        law_options={"modification": mc.sigma_modification(0.5)}, horizon=0.5)
    blocks = twr.controller_blocks("mrac", scenario).blocks
    assert blocks[0].params["modification"] == mods.sigma_modification(0.5)
    # sigma-mod on the TWR: the gain derivative gains -sigma K1 Gx
    law, plain = blocks[0], twr.controller_blocks("mrac", twr.paper_scenario()).blocks[0]
    gains = np.concatenate([np.eye(2, 3).ravel(), np.eye(2, 3).ravel()])
    signals = np.array([0.2, -0.1, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(
        law.dynamics(0.0, gains, signals) - plain.dynamics(0.0, gains, signals),
        -0.5 * gains, atol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        modified = twr.simulate(scenario)
        unmodified = twr.simulate(scenario.replace(law_options={}))
    K1m, _ = mc.gain_trajectories(modified)
    K1u, _ = mc.gain_trajectories(unmodified)
    # leakage pulls the gains towards zero relative to the paper's law
    assert np.linalg.norm(K1m[:, :, -1]) < np.linalg.norm(K1u[:, :, -1])


def test_create_mrac_iosystem_and_simulate_linear_pass_law_options():
    """A matched plant (A - B K1* = Am with K1* = I): the e-modified law
    in the generic loop has the e-mod derivative, and simulate_linear uses
    the scenario's law_options."""
    A, B = np.zeros((2, 2)), np.eye(2)
    plant = ct.ss(A, B, np.eye(2), np.zeros((2, 2)), inputs=["u[0]", "u[1]"],
                  outputs=["x[0]", "x[1]"], name="plant")
    refmodel = mc.reference_model(-np.eye(2), np.eye(2))
    law, loop = mc.create_mrac_iosystem(
        plant, refmodel, law_options={"modification": mc.e_modification(0.4)})
    assert law.params["modification"] == mods.e_modification(0.4)
    K1, K2 = np.array([[1.0, 0.2], [0.0, 1.0]]), np.eye(2)
    x, xm, r = np.array([0.3, -0.2]), np.array([0.1, 0.1]), np.array([1.0, 0.0])
    s = (x - xm) / 2            # P = I/2 for Am = -I, Q = I; B = I
    got1, got2 = law_rate(law, K1, K2, x, xm, r)
    leak = 0.4 * np.linalg.norm(s)
    np.testing.assert_allclose(got1, np.outer(s, x) - leak * K1, atol=1e-12)
    np.testing.assert_allclose(got2, -np.outer(s, r) - leak * K2, atol=1e-12)
    scenario = twr.paper_scenario().replace(
        law_options={"modification": mc.sigma_modification(1.0)})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        modified = twr.simulate_linear(scenario, horizon=1.0)
        plain = twr.simulate_linear(scenario.replace(law_options={}), horizon=1.0)
    assert not np.allclose(modified.states, plain.states)
