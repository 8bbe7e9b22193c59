"""How report.md shows a table: column headers with units, cell formats, marks for missing values.

Only the rendering: ``tables.json`` and the CSV files keep the row keys and the
unrounded values (``gantry check`` and the tests read them).

* **Headers**: a key's unit comes from :data:`UNITS` or from its unit suffix
  (``joint_ms`` -> ``joint [ms]``); the reference suffixes read ``(thesis)``,
  ``(sim - thesis)``, ``(previous)``: ``joint_ms_thesis`` -> ``joint (thesis) [ms]``.
* **Cells**: one format per kind of quantity, the same in every table
  (:func:`format_value`): settling and other times in ms with one decimal,
  micrometres with one decimal, millimetres with two, forces in whole newtons,
  differences with their sign; other numbers with 5 significant digits. The
  thesis's printed values are shown as printed (their own precision).
* **Missing values**: :data:`NOT_SETTLED` where a settling time was computed but
  the signal did not settle within the horizon, :data:`NOT_APPLICABLE` where the
  value does not exist (no thesis value, no such signal for this run, a check
  that applies to the other kind of design).
"""

from __future__ import annotations

import math
import re
from typing import Any, Mapping

NOT_SETTLED = "not settled"
NOT_APPLICABLE = "n/a"
LEGEND = (f"Marks: *{NOT_SETTLED}* = the signal had not entered the ±10 µm corridor for good by the end of "
          f"the simulated horizon; *{NOT_APPLICABLE}* = not applicable (no such value for this row, e.g. no "
          "thesis value or a check of the other kind of design).")

#: unit of a key without a unit suffix ("" = dimensionless)
UNITS: dict[str, str] = {
    "omega": "rad/s", "alpha": "1/m", "c1": "1/√kg", "c2": "1/√kg", "c3": "1/√kg", "c4": "1/√kg", "zeta": "",
    "x_H": "m", "v_max": "m/s", "a_max": "m/s²", "t_r": "s", "j_max": "m/s³", "sigma_max": "MPa",
    "sigma_max_at_a_opt": "MPa", "tau_max_1": "MPa", "tau_max_2": "MPa", "max_pole_modulus": "rad/s",
    "peak_velocity": "m/s", "peak_acceleration": "m/s²", "rho_worst_x_H": "m", "prewarp_x_H": "m",
    **{f"omega_{i}": "rad/s" for i in range(1, 10)},
}
#: keys whose unit sits inside the name
SPECIAL: dict[str, tuple[str, str]] = {"T_s_ms_at_thesis_params": ("T_s at the thesis's (a_max, v_max)", "ms"),
                                       "joint_ensemble": ("joint ensemble: median [p10-p90]", "ms"),
                                       "tip_ensemble": ("tip ensemble: median [p10-p90]", "ms"),
                                       "head_y_ms": ("head_y (offset removed)", "ms")}
#: unit suffixes of keys, longest first
UNIT_SUFFIXES: tuple[tuple[str, str], ...] = (("_rad_s", "rad/s"), ("_pct", "%"), ("_ms", "ms"), ("_mm", "mm"),
                                              ("_um", "µm"), ("_cm", "cm"), ("_N", "N"), ("_s", "s"))
#: reference suffixes and how headers read them
REFERENCE_SUFFIXES: tuple[tuple[str, str], ...] = (("_thesis", "thesis"), ("_diff", "sim − thesis"),
                                                   ("_prev", "previous"))
#: decimals of a value by unit (other numbers: 5 significant digits)
DECIMALS: dict[str, int] = {"ms": 1, "µm": 1, "mm": 2, "N": 0}
#: keys with a unit but shown with 5 significant digits (parameters rather than results: T = 0.05 ms)
GENERAL_KEYS = frozenset({"T_ms", "T_s"})


def split_key(key: str) -> tuple[str, str, str]:
    """(label, reference, unit) of a row key: ``joint_ms_thesis`` -> ("joint", "thesis", "ms")."""
    base, ref = key, ""
    for suffix, text in REFERENCE_SUFFIXES:
        if base.endswith(suffix) and len(base) > len(suffix):
            base, ref = base[: -len(suffix)], text
            break
    if base in SPECIAL:
        label, unit = SPECIAL[base]
        return label, ref, unit
    if base in UNITS:
        return base, ref, UNITS[base]
    for suffix, unit in UNIT_SUFFIXES:
        if base.endswith(suffix) and len(base) > len(suffix):
            return base[: -len(suffix)], ref, unit
    return base, ref, ""


#: prefix of the keys of design weights in a table (Table 5.3: the weights each beam's design used)
WEIGHT_PREFIX = "w:"


def header(key: str) -> str:
    """Column header of a row key, with its unit: ``tip_offset_um`` -> ``tip_offset [µm]``;
    a design weight ``w:omega`` -> ``weight omega [rad/s]``."""
    if key.startswith(WEIGHT_PREFIX) and len(key) > len(WEIGHT_PREFIX):
        return "weight " + header(key[len(WEIGHT_PREFIX):])
    label, ref, unit = split_key(key)
    text = label + (f" ({ref})" if ref else "")
    return text + (f" [{unit}]" if unit else "")


def format_value(value: Any, key: str = "") -> str:
    """One cell, formatted by the kind of quantity of its column (module docstring)."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float) and math.isnan(value):
        return "nan"
    if isinstance(value, (int, float)):
        _label, ref, unit = split_key(key)
        if ref == "thesis" or isinstance(value, int) or key in GENERAL_KEYS:
            return _general(value)
        if unit in DECIMALS:
            text = f"{value:.{DECIMALS[unit]}f}"
            if ref == "sim − thesis" and value >= 0:
                text = "+" + text
            return "0" if re.fullmatch(r"[+-]?0(\.0*)?", text) and DECIMALS[unit] == 0 else text
        return _general(value)
    if isinstance(value, dict) and set(value) == {"real", "imag"}:
        return format_value(complex(value["real"], value["imag"]))
    if isinstance(value, complex):
        sign = "+" if value.imag >= 0 else "−"
        return f"{_general(value.real)} {sign} {_general(abs(value.imag))}j"
    if isinstance(value, (list, tuple)):
        items = [format_value(v) for v in value[:6]]
        return "[" + ", ".join(items) + (f", ... ({len(value)} values)" if len(value) > 6 else "") + "]"
    return str(value)


def _general(value: float | int) -> str:
    """5 significant digits, scientific notation outside 1e-4 ... 1e5 (e.g. ``1e-07``, ``1e+08``)."""
    if isinstance(value, int):
        return str(value)
    if value == 0:
        return "0"
    return f"{value:.5g}"


def missing_mark(row: Mapping[str, Any], key: str, unsettled: tuple[str, ...]) -> str:
    """Mark of an empty cell: :data:`NOT_SETTLED` for a settling column whose value was computed (key in the
    row, value None), :data:`NOT_APPLICABLE` otherwise."""
    return NOT_SETTLED if key in unsettled and key in row else NOT_APPLICABLE


def cell(row: Mapping[str, Any], key: str, unsettled: tuple[str, ...] = ()) -> str:
    """The Markdown cell of ``row[key]`` (pipes escaped)."""
    value = row.get(key)
    text = missing_mark(row, key, unsettled) if value is None else format_value(value, key)
    return text.replace("|", "\\|")


_PLUS_MINUS = re.compile(r"\+-(?=\s?[\d.])")
_MICRO = re.compile(r"(?<![\w`])um(?=\b)(?!_)")


def prose(text: str) -> str:
    """Report text with proper symbols outside code spans: ``+-10 um`` -> ``±10 µm``."""
    parts = text.split("`")
    for i in range(0, len(parts), 2):            # even parts are outside backticks
        parts[i] = _MICRO.sub("µm", _PLUS_MINUS.sub("±", parts[i]))
    return "`".join(parts)


def is_thesis_number(table_id: str) -> bool:
    """True for the thesis's numbering (``2.2``, ``4.1``, ``A.1``); False for gantry's own tables (``eig``)."""
    return re.fullmatch(r"[0-9A-Z]+\.[0-9]+", table_id) is not None


def heading(table_id: str, title: str) -> str:
    """The Markdown heading of a table: ``Table 4.1: <title>`` for the thesis's tables, the title alone for
    gantry's own (whose ids, e.g. ``eig`` or ``gamma``, only name the CSV file)."""
    t = prose(title)
    return f"Table {table_id}: {t}" if is_thesis_number(table_id) else t


#: the columns of settling times: an empty cell there means "not settled" (report.md)
SETTLING_COLUMNS = ("joint_ms", "tip_ms", "tip_raw_ms", "head_y_ms", "head_x_ms", "joint_ms_prev", "tip_ms_prev",
                    "worst_ms")


def failure_reason(error: str) -> str:
    """A design failure's reason for a table cell: without the cache-file preamble and the unset region fields."""
    err = str(error)
    for cls in ("VerificationError: ", "InfeasibleError: ", "SolverError: "):
        err = err.split(cls, 1)[-1]
    return err.replace(", 'min_decay': None, 'max_decay': None, 'max_angle_deg': None, "
                       "'disk_center': None, 'disk_radius': None", "")[:300]
