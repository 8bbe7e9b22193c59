"""Benchmarks of Namerikawa (1996): computed values against the printed ones.

Printed references come from gantry.bench.namerikawa_printed (equation numbers in each entry).
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from gantry.bench.ems import ems_central_k1, ems_model, ems_mu_peak, ems_printed_controller
from gantry.bench.magnetic_bearing import magnetic_bearing_axis, magnetic_bearing_model, ncf_stability_margin, shaped_plant
from gantry.bench.namerikawa import run_namerikawa_bench
from gantry.bench.pantograph import pantograph_box_stability, pantograph_model, pantograph_printed_controller
from gantry.bench.zpk import match_roots, zpk_of
from gantry.bench.namerikawa_printed import printed
from gantry.errors import ParameterError


@pytest.fixture(scope="module")
def k1_central():
    return ems_central_k1(gamma=1.3, model="printed")


def test_ems_nominal_model_reproduces_3_13():
    # (3.13): G_nom = -36.27 / ((s + 66.94)(s - 66.94)(s + 45.69)), from (3.12)
    z = zpk_of(ems_model("printed"))
    assert z.gain == pytest.approx(printed("ems.G_nom.gain"), rel=1e-3)
    _, rel = match_roots(z.poles, printed("ems.G_nom.poles"))
    assert np.max(rel) < 1e-4


def test_ems_central_controller_matches_3_28(k1_central):
    # (3.28): gain within 2 %, every zero and pole within 1 %
    z = zpk_of(k1_central.K)
    assert z.gain == pytest.approx(printed("ems.K1.gain"), rel=0.02)
    _, rz = match_roots(z.zeros, printed("ems.K1.zeros"))
    _, rp = match_roots(z.poles, printed("ems.K1.poles"))
    assert len(z.zeros) == 6 and len(z.poles) == 7
    assert np.max(rz) < 0.01 and np.max(rp) < 0.01
    assert k1_central.closed_loop_norm < 1.3


def test_printed_3_12_not_table_3_1_was_used_for_k1(k1_central):
    # K1 cancels the stable plant poles; the printed zeros -45.69, -66.94 are those of (3.12),
    # the Table 3.1 recomputation puts them at -45.67, -67.05 (docs/namerikawa.md)
    zp = zpk_of(k1_central.K).zeros
    zt = zpk_of(ems_central_k1(gamma=1.3, model="table").K).zeros
    ref = np.array([-45.69, -66.94])
    err_p = np.max(match_roots(zp, ref)[1])
    err_t = np.max(match_roots(zt, ref)[1])
    assert err_p < 1e-4 < 1e-3 < err_t


def test_print_explained_by_gamma_slightly_below_1_3():
    # hypothesis (docs/namerikawa.md): K1 was computed at a gamma just below 1.3. Fitting gamma to ONE printed
    # number (the fastest pole -734.7) must then reproduce the other 12 printed numbers of (3.28) to 0.3 %
    from gantry.bench.ems import ems_gamma_reproducing_print

    g = ems_gamma_reproducing_print()
    assert 1.29 < g < 1.3
    z = zpk_of(ems_central_k1(gamma=g).K)
    assert z.gain == pytest.approx(printed("ems.K1.gain"), rel=3e-3)
    assert np.max(match_roots(z.zeros, printed("ems.K1.zeros"))[1]) < 3e-3
    assert np.max(match_roots(z.poles, printed("ems.K1.poles"))[1]) < 3e-3


def test_k2_rebuilt_from_first_order_d_fit():
    # (3.29)-(3.30): K step at gamma_2 = 1.0 with D(s) = g (s+176.6)/(s+15.75) (shape read off K2, gain g fitted to
    # our mu D-scales): zeros within 0.5 %, all poles but the fastest within 2 % (docs/namerikawa.md)
    from gantry.bench.ems import ems_k2_diagnostic

    res, g = ems_k2_diagnostic()
    z = zpk_of(res.K)
    assert np.max(match_roots(z.zeros, printed("ems.K2.zeros"))[1]) < 5e-3
    perr = np.sort(match_roots(z.poles, printed("ems.K2.poles"))[1])
    assert perr[-2] < 0.02 and perr[-1] < 0.15


def test_ems_mu_printed_k1_not_robust_k2_robust():
    # text after (3.28): peak of mu with K1 not below 1; after (3.30): with K2 below 1.
    w = np.logspace(-1, 4, 150)
    s1 = ems_mu_peak(ems_printed_controller("K1"), omega=w)
    s2 = ems_mu_peak(ems_printed_controller("K2"), omega=w)
    assert s1.peak_lower >= 1.0
    assert s2.peak_upper < 1.0
    # two 1x1 complex blocks: the D-scaled bound is exact, so both bounds agree (2.42)
    assert np.allclose(s1.upper, s1.lower, rtol=1e-6)
    assert s1.peak_upper >= s1.peak_lower


def test_magnetic_bearing_eps_max_4_significant_digits():
    # (3.59), (3.62): eps_max = 0.19944 (vertical), 0.27432 (horizontal)
    ev = ncf_stability_margin(shaped_plant("v"))
    eh = ncf_stability_margin(shaped_plant("h"))
    assert float(f"{ev:.4g}") == pytest.approx(float(f"{printed('mb.eps_v_max'):.4g}"))
    assert float(f"{eh:.4g}") == pytest.approx(float(f"{printed('mb.eps_h_max'):.4g}"))
    assert abs(ev - printed("mb.eps_v_max")) < 5e-6 and abs(eh - printed("mb.eps_h_max")) < 5e-6


def test_magnetic_bearing_full_model_decouples_at_zero_speed():
    # (3.55): at p = 0 the 12-state model is block diagonal diag(G_v, G_h)
    G = magnetic_bearing_model(0.0)
    Gv, Gh = magnetic_bearing_axis("v"), magnetic_bearing_axis("h")
    ev = np.sort_complex(np.linalg.eigvals(G.A))
    ref = np.sort_complex(np.concatenate([np.linalg.eigvals(Gv.A), np.linalg.eigvals(Gh.A)]))
    assert np.allclose(ev, ref)
    assert not np.allclose(magnetic_bearing_model(300.0).A, G.A)


def test_pantograph_transfer_function_4_16_three_digits():
    # (4.16) coefficients (numerator and denominator) to 3 significant digits
    tf = control.tf(pantograph_model())
    num, den = np.asarray(tf.num[0][0]), np.asarray(tf.den[0][0])
    num, den = num / den[0], den / den[0]
    pn = np.real(printed("pg.G.gain") * np.poly(printed("pg.G.zeros")))
    pd = np.real(np.poly(printed("pg.G.poles")))
    assert np.all(np.abs(num - pn) / np.abs(pn) < 5e-4)
    assert np.all(np.abs(den - pd) / np.abs(pd) < 5e-4)


def test_pantograph_printed_row2_is_a_typo():
    # with the printed row 2 [0 0 0 0 1] A has a zero eigenvalue (x_1 not driven), unlike (4.16)
    G = pantograph_model()
    A = np.array(G.A)
    A[1] = [0, 0, 0, 0, 1]
    assert np.min(np.abs(np.linalg.eigvals(A))) < 1e-9
    assert np.min(np.abs(np.linalg.eigvals(G.A))) > 10


def test_pantograph_box_stability_printed_controllers():
    # Sec. 4.5: both printed controllers stabilize the plant; checked at the 32 vertices of Table 4.2
    for name in ("K_mu", "K_game"):
        bs = pantograph_box_stability(pantograph_printed_controller(name), n_grid=2)
        assert bs.n_points == 32
        assert bs.n_stable == 32 and bs.worst_abscissa < 0
    # a destabilizing check that can fail: positive feedback of K_game is unstable
    from gantry.robustness.lft import feedback_loop
    cl = feedback_loop(pantograph_model(), pantograph_printed_controller("K_game"), sign=+1.0)
    assert np.max(np.linalg.eigvals(cl.A).real) > 0


def test_bench_rows_have_required_keys():
    rows = run_namerikawa_bench(include_box=False)
    assert len(rows) > 20
    for r in rows:
        assert {"quantity", "computed", "printed"} <= set(r)
    assert any("eps_max" in r["quantity"] for r in rows)


def test_bad_inputs():
    with pytest.raises(ParameterError, match="name"):
        ems_printed_controller("K3")
    with pytest.raises(ParameterError, match="n_grid"):
        pantograph_box_stability(pantograph_printed_controller("K_mu"), n_grid=1)
    with pytest.raises(ParameterError, match="direction"):
        shaped_plant("x")
