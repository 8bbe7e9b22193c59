"""gantry.io.export and ``gantry export``: a design written as .mat / .json / .npz, read back with scipy.io /
json / numpy only, rebuilt with python-control, has the frequency responses of the original controller
(1e-9 relative at 50 frequencies and 3 head positions), for an LTI and a GS design.

Between grid points the GS controller is rebuilt with scipy's RegularGridInterpolator (bilinear), a second
implementation of the interpolation (4.28).
"""

from __future__ import annotations

import json

import control
import numpy as np
import pytest
import scipy.io
from scipy.interpolate import RegularGridInterpolator
from typer.testing import CliRunner

from stored_designs import relative_response_error

import gantry
from gantry.errors import ConfigError
from gantry.io.export import FORMATS, default_export_path

HEADS = [(0.23, -3.5), (0.4, 0.0), (0.57, 2.1)]    # three head positions (and rates) between grid points


def _read(path, fmt: str) -> dict:
    """The exported fields, read without gantry: A..D as (r, c, N) arrays, grid vectors, Ts, names."""
    if fmt == "mat":
        # as MATLAB sees it: no squeezing (A stays n x n x N, C 1 x n x N), cells of char arrays, column vectors
        K = scipy.io.loadmat(path, squeeze_me=False)["K"][0, 0]
        cell = lambda c: [str(x[0]) for x in c.ravel()]  # noqa: E731
        grid = K["grid"][0, 0]
        checks = K["checks"][0, 0]
        out = {m: K[m] for m in "ABCD"}
        out.update(InputName=cell(K["InputName"]), OutputName=cell(K["OutputName"]), Ts=float(K["Ts"][0, 0]),
                   gamma=float(K["gamma"][0, 0]), kind=str(K["kind"][0]),
                   checks={k: (str(checks[k][0]) if checks[k].dtype.kind == "U" else checks[k][0, 0])
                           for k in checks.dtype.names},
                   grid={k: (cell(grid[k]) if k == "names" else grid[k].ravel()) if k != "points" else grid[k]
                         for k in grid.dtype.names})
    elif fmt == "json":
        K = json.loads(path.read_text())
        out = {m: np.array(K[m]) for m in "ABCD"}
        out.update({k: K[k] for k in ("InputName", "OutputName", "Ts", "gamma", "kind", "checks", "grid")})
    else:
        with np.load(path, allow_pickle=False) as z:
            out = {m: z[m] for m in "ABCD"}
            out.update(InputName=z["InputName"], OutputName=z["OutputName"], Ts=float(z["Ts"]), gamma=float(z["gamma"]),
                       kind=str(z["kind"]), checks={k[7:]: z[k][()] for k in z.files if k.startswith("checks.")},
                       grid={k[5:]: z[k] for k in z.files if k.startswith("grid.")})
    return out


def _rebuild(f: dict, x_H: float, x_H_dot: float) -> control.StateSpace:
    """The exported controller at (x_H, x_H_dot): the one matrix set (LTI), or bilinear interpolation of the
    stacked grid, point k = i + q j."""
    if f["A"].shape[2] == 1:
        mats = [f[m][:, :, 0] for m in "ABCD"]
    else:
        th, rt = np.asarray(f["grid"]["x_H"], float), np.asarray(f["grid"]["x_H_dot"], float)
        mats = []
        for m in "ABCD":
            M = np.asarray(f[m]).reshape(f[m].shape[0], f[m].shape[1], rt.size, th.size)   # [r, c, j, i]
            M = np.transpose(M, (3, 2, 0, 1))                                                 # [i, j, r, c]
            mats.append(RegularGridInterpolator((th, rt), M, method="linear")((x_H, x_H_dot)))
    return control.ss(*mats, f["Ts"], inputs=[str(s) for s in f["InputName"]],
                      outputs=[str(s) for s in np.atleast_1d(f["OutputName"])])


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("method", ["zoh", "cont"])
def test_gs_round_trip(gs_design, tmp_path, fmt, method):
    path = gantry.export_design(gs_design, tmp_path / f"K.{fmt}", method=method)
    f = _read(path, fmt)
    q = gs_design.arrays["theta_grid"].size
    assert f["A"].shape == (4, 4, 2 * q) and f["B"].shape == (4, 2, 2 * q) and f["D"].shape == (1, 2, 2 * q)
    assert list(f["grid"]["names"]) == ["x_H", "x_H_dot"] and list(np.ravel(f["grid"]["shape"])) == [q, 2]
    np.testing.assert_array_equal(np.asarray(f["grid"]["points"])[q + 1], [gs_design.arrays["theta_grid"][1], 3.5])
    assert f["Ts"] == (0.0 if method == "cont" else 1e-4) and f["kind"] == "GS" and f["gamma"] == 4.2
    assert f["checks"]["solver_status"] == "optimal" and float(f["checks"]["dense_max_eig"]) == -1e-6
    for x_H, x_H_dot in HEADS:
        rebuilt = _rebuild(f, x_H, x_H_dot)
        assert rebuilt.input_labels == ["r", "e_J"] and rebuilt.output_labels == ["u_K"]
        assert relative_response_error(rebuilt, gs_design.at(x_H, x_H_dot, method=method)) < 1e-9


@pytest.mark.parametrize("fmt", FORMATS)
def test_lti_round_trip(lti_design, tmp_path, fmt):
    path = gantry.export_design(lti_design, tmp_path / f"K.{fmt}")
    f = _read(path, fmt)
    n = lti_design.arrays["zoh_A"].shape[0]
    assert f["A"].shape == (n, n, 1) and f["Ts"] == 1e-4 and f["gamma"] == lti_design.gamma
    assert bool(f["checks"]["closed_loop_stable"]) and "reconstruction_cond" not in f["checks"]   # "nan" left out
    for x_H, _ in HEADS:
        assert relative_response_error(_rebuild(f, x_H, 0.0), lti_design.at(x_H)) < 1e-9


def test_json_is_strict(lti_design, tmp_path):
    text = gantry.export_design(lti_design, tmp_path / "K.json").read_text()
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c}"))


def test_bad_format_and_unstored_default_path(lti_design, tmp_path):
    with pytest.raises(ConfigError, match=r"export format 'txt' \(file .*K.txt\); allowed: \['mat', 'json', 'npz'\]"):
        gantry.export_design(lti_design, tmp_path / "K.txt")
    with pytest.raises(ConfigError, match="not stored; give the output file"):
        default_export_path(lti_design, "mat")
    assert not list(tmp_path.iterdir())      # nothing written


def test_cli_export_writes_next_to_the_design(gs_design, tmp_path):
    from cli.main import app

    res = CliRunner().invoke(app, ["export", str(gs_design.path), "--format", "mat"])
    assert res.exit_code == 0, res.output
    out = tmp_path / "GS-test.mat"
    assert out.is_file() and str(out) in res.output.replace("\n", "")
    f = _read(out, "mat")
    assert relative_response_error(_rebuild(f, 0.4, 0.0), gs_design.at(0.4, 0.0)) < 1e-9
    bad = CliRunner().invoke(app, ["export", str(tmp_path / "missing"), "--format", "json"])
    assert bad.exit_code == 2 and "no stored design at" in bad.output
    wrong = CliRunner().invoke(app, ["export", str(gs_design.path), "--format", "xls"])
    assert wrong.exit_code == 2 and "'xls' is not one of" in wrong.output


def test_cli_export_from_an_experiment_and_design_id(lti_design, tmp_path):
    from small_experiments import small_lti

    from cli.main import app
    from gantry.io.controller_store import save_design

    exp = tmp_path / "ex.yaml"
    exp.write_text(small_lti("ex"))
    save_design(tmp_path / "r" / "ex" / "designs" / "LTI", lti_design.record, lti_design.arrays)
    out = tmp_path / "K.json"
    res = CliRunner().invoke(app, ["export", str(exp), "--design", "LTI", "--results", str(tmp_path / "r"),
                                   "--format", "json", "-o", str(out), "--method", "tustin"])
    assert res.exit_code == 0, res.output
    f = _read(out, "json")
    assert relative_response_error(_rebuild(f, 0.4, 0.0), lti_design.to_statespace("tustin")) < 1e-9
    missing = CliRunner().invoke(app, ["export", str(exp), "--results", str(tmp_path / "r")])
    assert missing.exit_code == 2 and "--design None: give the id of one of its designs; allowed: ['LTI']" in missing.output
    unstored = CliRunner().invoke(app, ["export", str(exp), "--design", "LTI", "--results", str(tmp_path / "other")])
    assert unstored.exit_code == 2 and "run 'gantry design" in unstored.output


@pytest.mark.parametrize("which", ["lti", "gs"])
def test_the_matlab_recipe_shipped_with_the_mat_rebuilds_the_design(lti_design, gs_design, tmp_path, which):
    # issue 28: the recipe lived in a docstring and failed for LTI designs (grid shape [1]); empty fields
    # read back as [[None]]. Here the .m file's steps are done as MATLAB does them (column-major reshape).
    from gantry.io.export import MATLAB_RECIPE

    design = lti_design if which == "lti" else gs_design
    path = gantry.export_design(design, tmp_path / "K.mat")
    recipe = (tmp_path / "gantry_to_pss.m").read_text()
    assert recipe == MATLAB_RECIPE and "sz = double(K.grid.shape(:)');" in recipe and "pss(sys, rgrid(" in recipe
    K = scipy.io.loadmat(path, squeeze_me=False)["K"][0, 0]
    grid = K["grid"][0, 0]
    sz = [int(v) for v in np.ravel(grid["shape"])]
    n = K["A"].shape[0]
    A = K["A"].reshape((n, n, sz[0], sz[1]), order="F")            # reshape(K.A, n, n, sz(1), sz(2))
    D = K["D"].reshape((K["D"].shape[0], -1, sz[0], sz[1]), order="F")
    mats = design.matrices(design.default_method)
    if which == "lti":
        assert sz == [1, 1] and grid["names"].size == 0                          # isempty(K.grid.names): an ss
        assert np.array_equal(A[:, :, 0, 0], mats[0]) and np.array_equal(D[:, :, 0, 0], mats[3])
        assert K["rate_bounds"][0, 0]["x_H"].size == 0 and grid["x_H"].size == 0   # empty arrays, not [[None]]
    else:
        q = design.arrays["theta_grid"].size
        assert sz == [q, 2]
        for i in (0, q // 2, q - 1):
            for j in (0, 1):
                assert np.array_equal(A[:, :, i, j], mats[0][i, j]) and np.array_equal(D[:, :, i, j], mats[3][i, j])
        assert [str(x[0]) for x in grid["names"].ravel()] == ["x_H", "x_H_dot"]
