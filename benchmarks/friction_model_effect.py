"""Effect of the friction model on the simulated settling times (docs/simulation.md, "Friction model").

Simulates the 0.5 m smooth move (half of the friction at each end, N = 5, compensated drive,
encoders quantized) for the two LTI readings and the default GS2 design with the saturation
slope sigma of (2.16) at 1e4 s/m (thesis model), 1e6 and 1e8 s/m (stiction, the runner's default).

Run::

    python benchmarks/friction_model_effect.py
"""

from __future__ import annotations

import dataclasses
import warnings

from gantry.motion.profile import head_profile, thesis_profile
from gantry.params import PROTOTYPE
from gantry.simulation import Scenario, ScheduledGrid, simulate
from gantry.simulation.controller import DiscreteLTI
from gantry.simulation.scenario import FrictionSplit


def _controllers():
    from gantry.designs.figure_4_1 import READINGS
    from gantry.designs.gs import design_gs
    from gantry.designs.lti import THESIS_GAMMA_OPTIONS, design_lti

    out = {}
    for lab, kw in (("LTI", {}), ("LTI-1.67", dict(reading=READINGS["q1_k_normalized"],
                                                    options=THESIS_GAMMA_OPTIONS))):
        K = design_lti(**kw).final_controller
        out[lab] = DiscreteLTI.from_continuous(K.A, K.B, K.C, K.D, T=1e-4, name=lab)
    out["GS2"] = ScheduledGrid.from_object(design_gs("GS2").controller)
    return out


def main() -> None:
    warnings.filterwarnings("ignore")
    ctrls = _controllers()
    print("| controller | head | " + " | ".join(f"sigma = {s:g}: joint / tip [ms]" for s in (1e4, 1e6, 1e8)) + " |")
    for lab, ctrl in ctrls.items():
        for case in (dict(head_fixed=0.2), dict(head_fixed=0.4), dict(head_fixed=0.6),
                     dict(head_profile=head_profile())):
            cells = []
            for ks in (1e4, 1e6, 1e8):
                p = dataclasses.replace(PROTOTYPE, friction=dataclasses.replace(PROTOTYPE.friction, sat_slope=ks))
                r = simulate(Scenario(name="x", beam_profile=thesis_profile(500, "smooth"), horizon=1.5,
                                      controller=ctrl, friction=FrictionSplit.rails(), **case), params=p)
                m = r.metrics
                f = lambda v: "-" if v is None else f"{v:.0f}"  # noqa: E731
                cells.append(f"{f(m.joint.time_ms)} / {f(m.tip.time_ms)}")
            print(f"| {lab} | {case.get('head_fixed', 'moving')} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
