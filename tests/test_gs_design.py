"""Tests of gantry.designs.gs: the GS generalized plants (Figures 4.7, 4.8) and the GS designs (Section 4.2.3)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gantry.designs.gs import (CONTROLLER_GRID, DESIGN_GRID, VERIFY_GRID, default_gs_options, design_gs,
                               gs_lpv_plant, gs_plant, gs_weights)
from gantry.errors import ParameterError


def _dc_gain_weight_states(P, out: str, inp: str) -> float:
    """DC gain of the path through the W_z1 states only (r does not reach the beam with u = 0)."""
    iw = [i for i, s in enumerate(P.state_names) if s.startswith("W_z1_")]      # block W_z1's states
    assert iw
    i, o = P.w_names.index(inp), P.z_names.index(out)
    A = P.A[np.ix_(iw, iw)]
    return float(P.D11[o, i] - P.C1[o, iw] @ np.linalg.solve(A, P.B1[iw, i]))


def test_grids_are_the_thesis_grids(thesis):
    d = thesis["designs"]
    assert list(DESIGN_GRID) == d["gs_design_grid"]                       # (4.30)
    assert len(VERIFY_GRID) == 401 and VERIFY_GRID[0] == 0.2 and VERIFY_GRID[-1] == 0.6
    assert len(CONTROLLER_GRID) == d["gs_controller_grid"]["q"] == 41


def test_weights_are_the_thesis_parameters(thesis):
    for kind in ("GS1", "GS2", "GS3"):
        w = gs_weights(kind)
        ref = thesis["designs"][kind]
        for key in ("omega", "W_d1", "W_d2", "W_z3"):
            assert getattr(w, key) == ref[key]
    assert gs_weights("GS1").c_I == thesis["designs"]["GS1"]["c_I"]
    assert list(gs_weights("GS3").W_z1_mix) == thesis["designs"]["GS3"]["W_z1_mix"]
    with pytest.raises(ParameterError, match="Unknown weight"):
        gs_weights("GS2", W_z9=1.0)
    with pytest.raises(ParameterError, match="kind"):
        gs_weights("GS4")


@pytest.mark.parametrize("kind, n, ny, nw, rank21", [("GS1", 9, 2, 3, 2), ("GS2", 7, 2, 3, 2), ("GS3", 7, 3, 4, 3)])
def test_plant_structure(kind, n, ny, nw, rank21):
    # Section 4.2.3: z2 dropped (thesis; GS1, GS2 default): D12 = 0, a singular problem; GS3 keeps z2 = 1e-5 u_K
    # and one noise per sensor (deviation, docs/gs_design.md); with one d2 on both sensors (w = [r, d1, d2],
    # (4.32)) D21 loses full row rank; only A and B1 depend on x_H
    P1, P2 = gs_plant(0.25, kind=kind), gs_plant(0.55, kind=kind)
    assert (P1.n, P1.ny, P1.nw, P1.nu) == (n, ny, nw, 1)
    if kind == "GS3":
        assert P1.D12[P1.z_names.index("z2"), 0] == pytest.approx(1e-5)
    else:
        assert "z2" not in P1.z_names and np.all(P1.D12 == 0)
    Pz = gs_plant(0.25, weights=gs_weights(kind, W_z2=1e-5))
    assert Pz.D12[Pz.z_names.index("z2"), 0] == pytest.approx(1e-5)
    for name in ("B2", "C1", "C2", "D11", "D21"):
        np.testing.assert_array_equal(getattr(P1, name), getattr(P2, name))
    assert not np.allclose(P1.A, P2.A) and not np.allclose(P1.B1, P2.B1)
    assert np.linalg.matrix_rank(P1.D21) == rank21
    if kind == "GS3":   # the thesis's one shared d2 loses full row rank
        P3 = gs_plant(0.25, weights=gs_weights(kind, shared_d2=True, W_z2=0.0))
        assert P3.nw == 3 and np.linalg.matrix_rank(P3.D21) == 2 and np.all(P3.D12 == 0)


def test_two_mode_design_model_adds_the_second_bending_mode():
    # design_modes = 2: the beam (2.22) with N = 2 in the design plant, 2 more states, whose extra pole pair is
    # the second bending mode of lpv_beam(params, 2) (analytic: the same eigenvalues); z3 still weights q1 only
    from gantry.designs.gs import default_gs_options
    from gantry.model.beam import lpv_beam
    from gantry.params import PROTOTYPE

    P1 = gs_plant(0.4, kind="GS2")
    P2 = gs_plant(0.4, weights=gs_weights("GS2", design_modes=2))
    assert P2.n == P1.n + 2 and P2.z_names == P1.z_names
    beam = np.linalg.eigvals(np.asarray(lpv_beam(PROTOTYPE, 2).state_space(0.4).A))
    w2 = np.max(np.abs(beam))
    assert np.min(np.abs(np.abs(np.linalg.eigvals(P2.A)) - w2)) < 1e-6 * w2
    assert np.min(np.abs(np.abs(np.linalg.eigvals(P1.A)) - w2)) > 0.1 * w2
    opts = default_gs_options(design_modes=2)
    assert opts.basis == "cubic" and opts.rebalance_iter == 2
    assert default_gs_options().basis == "quadratic" and default_gs_options().rebalance_iter == 0
    with pytest.raises(ParameterError, match="design_modes"):
        gs_weights("GS2", design_modes=0)


def test_gs2_weight_is_inverse_first_order_sensitivity():
    # (4.31)-(4.32): z1 = S_d^-1 e_J; at DC S_d(0) = 1e-7, so |z1/r| = 1e7 |e_J/r| with the loop open:
    # open loop (u = 0, beam at rest) e_J = r, hence DC gain from r to z1 ~ 1e7 (analytic)
    P = gs_plant(0.4, kind="GS2")
    g = _dc_gain_weight_states(P, "z1", "r")
    assert g == pytest.approx(1e7, rel=1e-3)


def test_gs3_mixes_joint_and_tip_errors():
    # (4.34): z1 = S_d^-1 (0.75 e_J + 0.25 e_T): with one noise per sensor the d2_J and d2_T feedthroughs to z1
    # are -0.75, -0.25 times W_d2; with the shared d2 (default, (4.32)) their sum -W_d2
    w = gs_weights("GS3")
    P4 = gs_plant(0.4, kind="GS3")      # default: one noise per sensor
    iz = P4.z_names.index("z1")
    np.testing.assert_allclose(P4.D11[iz, [P4.w_names.index("d2_J"), P4.w_names.index("d2_T")]],
                               [-0.75 * w.W_d2, -0.25 * w.W_d2])
    P = gs_plant(0.4, weights=gs_weights("GS3", shared_d2=True))
    assert P.w_names == ("r", "d1", "d2")
    assert P.D11[P.z_names.index("z1"), P.w_names.index("d2")] == pytest.approx(-w.W_d2)


def test_lpv_plant_rate_bounds():
    lpv = gs_lpv_plant("GS2")
    assert lpv.names == ("x_H",)
    assert lpv.parameter("x_H").rate_bounds == (-3.5, 3.5)
    np.testing.assert_allclose(lpv.grid["x_H"], DESIGN_GRID)


#: The progress texts of the gs2 fixture's design, in order.
GS2_EVENTS: list[str] = []


@pytest.fixture(scope="module")
def gs2():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return design_gs("GS2", progress=GS2_EVENTS.append)


def test_progress_reports_each_solve_with_its_bracket(gs2):
    # reference: the search's own record (its solves, its final bracket (lo, certified gamma))
    import re

    solves = [e for e in GS2_EVENTS if "; solve " in e]
    numbers = [int(re.search(r"; solve (\d+),", e).group(1)) for e in solves]
    assert numbers == sorted(numbers) and numbers[-1] == len(gs2.synthesis.solves)
    lo, hi = map(float, re.search(r"bracket \[([^,]+), ([^\]]+)\]", solves[-1]).groups())
    assert hi == pytest.approx(gs2.gamma, rel=1e-4) and lo == pytest.approx(gs2.synthesis.search.bracket[0], rel=1e-4)
    assert solves[0].startswith("min-gamma") and "certified" in solves[-1]
    assert GS2_EVENTS[-1].startswith(f"certified gamma {gs2.gamma:.5g} after {len(gs2.synthesis.solves)} solves")


def test_gs2_end_to_end(gs2, thesis):
    rec = gs2.record()
    # the thesis's structure: no z2; the pole region recorded
    assert rec["weights"]["W_z2"] is None
    assert rec["options"]["pole_region"]["max_modulus"] == 3e3 and rec["pole_region"]["passed"]
    # feasible, verified on the dense grid (4.15): max eig < 0, coupling > 0
    ver = rec["dense_verification"]
    assert rec["verified"] is True and ver["max_lmi_eig"] < 0 and ver["min_coupling_eig"] > 0
    assert ver["points"] == 401 and ver["rate_vertices"] == 2
    assert rec["gamma_thesis"] == thesis["designs"]["GS2"]["gamma"]
    # frozen-parameter stability: design model and 12th-order beam; 10 kHz loop with both
    assert all(c["stable"] for c in rec["frozen_checks"]), rec["frozen_checks"]
    assert len(rec["sampled_checks"]) == 2 and all(c["stable"] and c["points"] == 401 for c in rec["sampled_checks"])
    assert gs2.controller.q == 41 and gs2.controller.A.shape == (41, 2, 7, 7)
    # the search: a bracket that ends at the certified gamma, above the frozen lower bound
    lo, hi = rec["gamma_bracket"]
    assert lo <= hi == rec["gamma"]
    assert rec["frozen_lower_bound"]["lower_bound"] <= rec["gamma"]
    assert rec["solution_variant"] == "X(theta), Y(theta)"


def test_gs2_frozen_loops_meet_gamma(gs2):
    # independent: Hamiltonian H-inf norm of frozen closed loops (design plant, theta_dot = 0) <= gamma,
    # and >= the frozen Riccati optimum at that point (no controller beats it; eps-regularized estimate)
    from gantry.analysis.norms import hinf_norm
    from gantry.systems.lft import closed_loop_matrices

    lb = gs2.lower_bound
    for x in (0.2, 0.3, 0.6):
        K = gs2.continuous_controller(x, 0.0)   # SI units (the synthesis ran in design coordinates)
        norm, _ = hinf_norm(closed_loop_matrices(gs_plant(x, kind="GS2"), K))
        assert norm <= gs2.gamma * 1.001
        k = int(np.argmin(np.abs(lb.x_H - x)))
        assert norm >= lb.gamma[k] * (1 - 0.02 - 2 * lb.eps_gap)
    rec = gs2.record()["frozen_norm"]
    assert rec["passed"] and rec["points"] == 41 and rec["max_norm"] <= gs2.gamma * 1.01


def test_gs2_checks_are_one_record_and_the_worst_frozen_norm_agrees_with_slicot(gs2):
    # design_checks: the same Check record as the LTI result; each one passed, and the largest frozen
    # norm against a second algorithm (SLICOT AB13DD via control.linfnorm) at its x_H, relative 1e-3
    import control

    from gantry.designs.gs import design_checks
    from gantry.systems.lft import closed_loop_matrices

    checks = design_checks(gs2)
    names = [c.name for c in checks]
    # the dense verification checks (4.15) and the coupling (the region LMIs are imposed and checked at the
    # design points; the frozen poles against the region are the last check)
    assert names[:2] == ["lmi_4_15", "coupling"] and names[-2:] == ["frozen_norm", "pole_region"]
    assert sum(n.startswith("frozen_stability") for n in names) == 2 and sum(n.startswith("sampled") for n in names) == 2
    assert all(c.passed for c in checks), [c for c in checks if not c.passed]
    fn = checks[names.index("frozen_norm")]
    x = float(gs2.frozen_norm.x_H[int(np.argmax(gs2.frozen_norm.norm))])
    K = gs2.continuous_controller(x, 0.0)
    ref = float(control.linfnorm(control.ss(*closed_loop_matrices(gs_plant(x, kind="GS2"), K)))[0])
    assert fn.value == pytest.approx(ref, rel=1e-3) and fn.value <= fn.limit


def test_gs2_certified_gamma_beside_thesis(gs2, thesis):
    # issue 11: the certified gamma within 15 % of the thesis's 9.52 or below it, and not below the
    # frozen lower bound (docs/gs_design.md)
    g_th = thesis["designs"]["GS2"]["gamma"]
    assert g_th == pytest.approx(9.52)
    assert gs2.gamma <= 1.15 * g_th
    assert gs2.gamma >= gs2.lower_bound.lower_bound * 0.98


def test_gs2_poles_inside_the_region_and_10khz_margin(gs2):
    rec = gs2.record()["pole_region"]
    assert rec["design_points_min_margin"] >= 0 and rec["max_pole_modulus"] < 3e3 * 1.5
    assert all(c["worst_spectral_radius"] < 1.0 for c in gs2.record()["sampled_checks"])


def test_gs2_moving_head_move_stays_near_the_drive_limit(gs2):
    # the default pole region bounds the controller's gain: with |s| < 1e4 the certified GS2 (gamma 4.55)
    # drove u_K to 8.8 kN when the head stopped at x_H = 0.6 m (its rate terms X Y_dot) and ended the
    # 0.5 m move with an 84 mm peak error; with |s| < 3e3: 1.0 kN and 29 mm (docs/gs_design.md, section 2).
    # Reference: the drive limit F_max = 900 N and the thesis's ~22 mm peak error (GS1, Section 4.3).
    from gantry.errors import GantryWarning
    from gantry.motion.profile import head_profile, thesis_profile
    from gantry.simulation import Scenario, ScheduledGrid, simulate

    c = gs2.controller
    ctrl = ScheduledGrid(theta_grid=np.asarray(c.theta_grid), rate_pair=np.asarray(c.rate_bounds, dtype=float),
                         A=c.A, B=c.B, C=c.C, D=c.D, T=c.T, inputs=tuple(c.input_names), name="GS2")
    sc = Scenario(name="gs2-500-moving", beam_profile=thesis_profile(500, "smooth"), horizon=0.8,
                  controller=ctrl, head_profile=head_profile())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GantryWarning)
        m = simulate(sc).metrics
    assert m.peak_command < 2.0 * 900.0
    assert 1e3 * m.peak_error_motion < 40.0


def _moving_head_peak_command(d) -> float:
    """Peak u_K [N] of the 0.5 m smooth move with the moving head (0.8 s)."""
    from gantry.errors import GantryWarning
    from gantry.motion.profile import head_profile, thesis_profile
    from gantry.simulation import Scenario, ScheduledGrid, simulate

    c = d.controller
    ctrl = ScheduledGrid(theta_grid=np.asarray(c.theta_grid), rate_pair=np.asarray(c.rate_bounds, dtype=float),
                         A=c.A, B=c.B, C=c.C, D=c.D, T=c.T, inputs=tuple(c.input_names), name=d.kind)
    sc = Scenario(name="moving", beam_profile=thesis_profile(500, "smooth"), horizon=0.8, controller=ctrl,
                  head_profile=head_profile())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GantryWarning)
        return float(simulate(sc).metrics.peak_command)


def test_without_pole_region_the_10khz_loop_rejects_candidates_and_the_gain_grows(gs2):
    # issue 11 / 24: without the pole region (A_hat eliminated, the thesis's W_z2 = 0) the solutions near the
    # optimum have a 10 kHz loop that is unstable: the search rejects them. The back-off search still finds an
    # implementable gamma (4.65, below the region design's 4.90), but its controller drives u_K to 3.4 kN on
    # the moving-head move (drive limit F_max = 900 N) where the region design stays at 1.0 kN: the region
    # bounds the controller's gain (docs/gs_design.md, section 2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = design_gs("GS2", options=default_gs_options(pole_region=None))
    steps = d.record()["gamma_search"]["steps"]
    assert any(s["outcome"].startswith("rejected: 10 kHz") for s in steps)
    assert all(c["stable"] for c in d.record()["sampled_checks"])
    assert _moving_head_peak_command(d) > 2.0 * 900.0
    assert _moving_head_peak_command(gs2) < 1.2 * 900.0


def test_lower_bound_check_fires_below_the_frozen_optimum():
    from gantry.designs.gs import FrozenBound
    from gantry.designs.gs.checks import lower_bound_failure

    b = FrozenBound(x_H=np.array([0.2, 0.4]), gamma=np.array([3.0, 4.0]), eps=(1e-9, 1e-10),
                    table=np.array([[3.05, 3.0], [4.05, 4.0]]), eps_gap=0.0125, regularized=True)
    assert b.lower_bound == 4.0 and b.converged
    assert lower_bound_failure(4.2, b) is None and lower_bound_failure(3.9, b) is None   # within 4.5 %
    assert "bug" in lower_bound_failure(3.7, b)
    unsettled = FrozenBound(x_H=np.array([0.4]), gamma=np.array([350.0]), eps=(1e-9, 1e-10),
                            table=np.array([[500.0, 350.0]]), eps_gap=0.3, regularized=True)
    assert unsettled.lower_bound is None and lower_bound_failure(4.0, unsettled) is None


def test_scaled_lpv_plant_rates_are_per_scaled_time():
    from gantry.designs.gs import design_scaling
    from gantry.synthesis.scaling import transform_gridded

    sc = design_scaling(gs_weights("GS2"))
    lpv = transform_gridded(gs_lpv_plant("GS2"), sc)   # what hinf_lpv(..., coordinates=sc) solves on
    assert sc.omega0 == 1e3
    assert lpv.parameter("x_H").rate_bounds == pytest.approx((-3.5e-3, 3.5e-3))
    # norm-preserving: the w -> z block is unchanged, G_s,zw(j w / omega0) = G_zw(j w)
    P0, P1 = gs_plant(0.3, kind="GS2"), lpv.evaluate(x_H=0.3)

    def Gzw(P, s):
        return P.C1 @ np.linalg.solve(s * np.eye(P.n) - P.A, P.B1) + P.D11

    for w in (1.0, 400.0, 2e4):
        np.testing.assert_allclose(Gzw(P1, 1j * w / sc.omega0), Gzw(P0, 1j * w), rtol=1e-8, atol=1e-12)


def test_gs2_interpolation_error_q41_below_one_percent(gs2):
    from gantry.controllers.interpolation import interpolation_error

    rec = interpolation_error(gs2.continuous_controller, q=41, theta_range=(0.2, 0.6), rate_bounds=(-3.5, 3.5),
                              method="continuous", n_test=1)
    assert rec.relative_error < 0.01


def test_controller_construction_uses_the_designs_own_model(gs2):
    # (4.17)-(4.21) use the plant matrices: a design for another beam (Table 5.2: 40 % mass, 52.3 % I_z)
    # must build its controllers with that beam's plant, not the prototype's (the bug behind the light
    # beams' unstable 10 kHz loops, docs/tuning.md)
    from dataclasses import replace

    from gantry.designs.gs import final_controllers
    from gantry.params import PROTOTYPE

    light = PROTOTYPE.with_beam(rho_A=0.4 * PROTOTYPE.beam.rho_A, I_z=0.523 * PROTOTYPE.beam.I_z)
    d = replace(gs2, params=light)
    K_light = final_controllers(gs2.synthesis, gs2.weights, [0.4], params=light)
    K_proto = final_controllers(gs2.synthesis, gs2.weights, [0.4], params=PROTOTYPE)
    np.testing.assert_allclose(d.continuous_controller(0.4)[0], K_light[0][0])
    np.testing.assert_allclose(gs2.continuous_controller(0.4)[0], K_proto[0][0])
    assert not np.allclose(K_light[0][0], K_proto[0][0])


@pytest.mark.parametrize("kind", ["GS1", "GS3"])
def test_other_designs_end_to_end(kind, thesis):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = design_gs(kind)
    rec = d.record()
    assert rec["verified"] and rec["dense_verification"]["max_lmi_eig"] < 0
    assert all(c["stable"] for c in rec["frozen_checks"] + rec["sampled_checks"])
    assert d.gamma <= 1.15 * thesis["designs"][kind]["gamma"]
    assert d.gamma == pytest.approx(REFERENCE_GAMMA[kind], rel=5e-3)


def test_gs1_final_controller_filters_eps_by_G_I():
    # Section 4.1.2 / 4.2.3: K_final = K diag(1, G_I), G_I = (s + c_I)/s (4.8); check the frequency response
    from gantry.designs.gs import final_controller
    from gantry.params import PROTOTYPE

    rng = np.random.default_rng(0)
    AK = -np.eye(3) + 0.1 * rng.standard_normal((3, 3))
    BK, CK, DK = rng.standard_normal((3, 2)), rng.standard_normal((1, 3)), np.zeros((1, 2))

    class _Stub:
        def controllers(self, plants, theta, theta_dot, *, factorization):
            G = len(plants)
            return tuple(np.repeat(M[None], G, axis=0) for M in (AK, BK, CK, DK))

    w = gs_weights("GS1")
    A, B, C, D = final_controller(_Stub(), w, 0.4, 0.0, params=PROTOTYPE)
    assert A.shape == (4, 4)   # order n + 1 (thesis: 9 + 1 = 10)
    for s in (1j * 3.0, 1j * 300.0):
        K = CK @ np.linalg.solve(s * np.eye(3) - AK, BK) + DK
        Kf = C @ np.linalg.solve(s * np.eye(4) - A, B) + D
        np.testing.assert_allclose(Kf, K @ np.diag([1.0, (s + w.c_I) / s]), rtol=1e-10)


@pytest.mark.parametrize("kwargs, match", [
    (dict(pole_region="disk"), "PoleRegion"),
    (dict(ahat="implicit"), "ahat"),
    (dict(gamma_search="golden"), "gamma_search"),
    (dict(feasibility_radius=-1.0), "feasibility_radius"),
])
def test_lpv_options_are_validated(kwargs, match):
    from gantry.synthesis.lpv import LPVSynthesisOptions
    from gantry.synthesis.pole_region import PoleRegion

    with pytest.raises(ParameterError, match=match):
        LPVSynthesisOptions(**kwargs)
    with pytest.raises(ParameterError, match="ahat='basis'"):
        LPVSynthesisOptions(pole_region=PoleRegion(max_modulus=1.0), ahat="eliminated")


# ------------------------------------------------------------- the same gamma everywhere (issue 24)
#: Certified gammas of the back-off search on the developers' machine (docs/gs_design.md, section 3); a
#: redesign anywhere must reproduce them to 0.5 %.
REFERENCE_GAMMA = {"GS1": 3.10335, "GS2": 4.89510, "GS3": 5.75507}


def test_gs2_gamma_is_the_reference_and_the_frozen_norm_stays_below_it(gs2):
    assert gs2.gamma == pytest.approx(REFERENCE_GAMMA["GS2"], rel=5e-3)
    # the certificate holds with a margin that round-off cannot eat: the delivered controller's frozen norm
    # (Hamiltonian bisection, 41 x_H) is >= 1 % below the certified gamma
    assert gs2.frozen_norm.passed and np.max(gs2.frozen_norm.norm) <= 0.99 * gs2.gamma


def test_gs2_gamma_does_not_move_when_the_plant_moves_by_1e_10(gs2):
    import dataclasses

    from gantry.params import PROTOTYPE

    beam = dataclasses.replace(PROTOTYPE.beam, E=PROTOTYPE.beam.E * (1 + 1e-10))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = design_gs("GS2", params=dataclasses.replace(PROTOTYPE, beam=beam))
    assert d.gamma == pytest.approx(gs2.gamma, rel=5e-3)
    assert [s.outcome for s in d.synthesis.search.steps] == [s.outcome for s in gs2.synthesis.search.steps]


def test_gs2_gamma_does_not_move_with_other_blas_kernels_and_threads(gs2):
    """Another machine, as far as one machine can play it: OpenBLAS's Sandybridge kernels (AVX, no AVX-512)
    instead of the detected ones, two threads allowed (the synthesis limits BLAS to one)."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, OPENBLAS_CORETYPE="Sandybridge", OPENBLAS_NUM_THREADS="2", OMP_NUM_THREADS="2")
    code = ("import warnings; warnings.simplefilter('ignore'); from gantry.designs.gs import design_gs; "
            "print(repr(design_gs('GS2').gamma))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert float(out.stdout.strip().splitlines()[-1]) == pytest.approx(gs2.gamma, rel=5e-3)
