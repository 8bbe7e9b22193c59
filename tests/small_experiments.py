"""Small experiments for end-to-end tests: one LTI design (about 1.5 s) and short scenarios."""

from __future__ import annotations

#: The thesis's LTI design (Section 4.1.2, experiments/lti.yaml, literal reading).
LTI_DESIGN = ("  - id: LTI\n    type: LTI\n"
              "    weights: {omega: 400, zeta: 0.9, c_I: 1000, W_d1: 9.0e4, W_d2: 0.1, W_z2: 1.0e-10, W_z3: 6}\n")


def small_lti(name: str, distances_mm: tuple[int, ...] = (), *, horizon: float = 0.5, extra: str = "") -> str:
    """An experiment ``name`` with the LTI design and smooth moves of ``distances_mm`` with the head moving."""
    text = f"name: {name}\ndesigns:\n{LTI_DESIGN}"
    if distances_mm:
        profiles = ", ".join(f"{{distance_mm: {d}, type: smooth}}" for d in distances_mm)
        text += (f"scenarios:\n  - controllers: [LTI]\n    profiles: [{profiles}]\n    heads: [moving]\n"
                 f"    horizon: {horizon}\n    table: \"4.3\"\nsimulation: {{mcap: false}}\n")
    return text + extra
