"""Limits on experiment files and on the work they may ask for, with the reason for each.

Every bound here is checked when an experiment loads (before any design runs);
an experiment that exceeds one gets a :class:`gantry.errors.ConfigError` that
names the file, line, field, the bound and, in the error text, the reason.
docs/reliability.md lists them in one table.

The bounds are set one to three orders of magnitude beyond what the thesis's
experiments use, so that no sensible experiment meets them, while a typing
error (``q: 1e8``, ``horizon: 1e9``) is refused in milliseconds instead of
exhausting memory after the designs have run.
"""

from __future__ import annotations

# --------------------------------------------------------------------------- files (gantry.io.yaml_lines)
#: Largest experiment file [bytes]; the bundled thesis.yaml is ~3 kB.
MAX_FILE_BYTES = 1 << 20
#: Deepest nesting of mappings and sequences; the bundled files nest at most 5 deep.
MAX_DEPTH = 32
#: Most alias uses (``*name``) in one file; aliases are never needed by the bundled files.
MAX_ALIASES = 64
#: Most YAML nodes after expanding aliases (guards against "billion laughs"); thesis.yaml has ~500.
MAX_NODES = 20_000
#: Deepest chain of ``include:`` files (the bundled experiments use one level).
MAX_INCLUDE_DEPTH = 8

# --------------------------------------------------------------------------- names that become folders or files
#: Longest experiment name, design id or sweep name (each becomes a path component).
NAME_MAX = 64

# --------------------------------------------------------------------------- designs
#: Most controllers on the GS interpolation grid (4.23): arrays are (q, 2, n, n); the thesis uses 41 and
#: the dense verification grid 0.2:0.001:0.6 has 401 points.
Q_MAX = 401
#: Most points of a GS design grid (4.30): each adds LMI blocks; the thesis uses 7.
DESIGN_GRID_MAX = 41
#: Most flexible modes of a GS design model (2.22): the thesis uses 1; each mode adds 2 states to X and Y.
DESIGN_MODES_MAX = 3
#: Verification grid step [m]: at least 0.1 mm (4001 points on 0.4 m), at most 0.1 m.
VERIFY_STEP_MIN, VERIFY_STEP_MAX = 1e-4, 0.1
#: Largest |rate bound| of a GS design [m/s] (head velocity; the thesis uses 3.5, the drive cannot exceed ~5).
RATE_BOUND_MAX = 100.0
#: Range of a controller sampling time that no scenario simulates [s] (also the sampling study's T range).
T_MIN, T_MAX = 1e-6, 1e-2
#: Most sampling times of the sampling study (the issue asks for 5; each multiplies the runs).
SAMPLING_T_MAX_COUNT = 20

# --------------------------------------------------------------------------- scenarios and simulation
#: Longest simulated horizon [s]: 2e5 samples at 10 kHz (~100 MB of traces); the thesis uses 1.5 s.
HORIZON_MAX = 20.0
#: Longest explicit move [m] (the prototype's y-axis travels about 1 m).
DISTANCE_MAX = 10.0
#: Limits of an explicit profile: velocity [m/s], acceleration [m/s^2] (about 1000 g), rise time [s]
#: (Table 3.1's bang-bang profiles use t_r = 1e-7 s).
PROFILE_V_MAX, PROFILE_A_MAX = 100.0, 1.0e4
T_R_MIN, T_R_MAX = 1e-9, 1.0
#: A beam profile may ask the drive for up to this multiple of F_max (rigid-body force (3.15)): the
#: thesis's own Table 3.1 profiles ask up to 1.16 F_max; beyond 1.5 F_max the drive saturates through
#: most of the acceleration and the beam cannot follow the profile.
PROFILE_FORCE_FACTOR = 1.5
#: Log rate of the MCAP logs [Hz]: at least 1 Hz, at most the 10 kHz control rate.
LOG_RATE_MIN, LOG_RATE_MAX = 1.0, 1.0e4
#: Most simulated runs one experiment expands to (the whole thesis is 71).
SCENARIO_RUNS_MAX = 2000
#: Most members of an ensemble (simulation.ensemble.members; docs/uncertainty.md: 32 by default).
ENSEMBLE_MEMBERS_MAX = 1024
#: Most ensemble runs of one experiment (members x scenario runs): 64 000 runs of 1 s are about 1.5 h on 2 cores.
ENSEMBLE_RUNS_MAX = 64_000
#: Largest computation delay of the digital controller [samples] (the simulator supports 0 and 1).
DELAY_SAMPLES_MAX = 1
#: Most frozen head positions of the sampling study's spectral-radius check (an eigenvalue problem each).
STABILITY_POINTS_MAX = 401
#: Most values of one sweep (the beam study has 7).
SWEEP_VALUES_MAX = 1000
#: Trials of one tuning study (gantry tune): each is a full design plus its simulations (minutes for GS).
TUNE_TRIALS_MAX = 1000
