"""Before a stage's work: the results tree checked and the stray temporaries of killed runs removed.

Its own module so that the stages (gantry.runner.regression, gantry.runner.robust) import it at module top
without importing gantry.runner, which imports them (issue 26: that was the runner's one import cycle).
"""

from __future__ import annotations

from gantry.io.experiment import Experiment
from gantry.io.results import clean_stray_temporaries
from gantry.runner.options import RunOptions

__all__ = ["prepare"]


def prepare(exp: Experiment, opts: RunOptions) -> None:
    """Check the results folder and remove stray temporaries of killed runs (before a stage's work)."""
    opts.prepare(exp.name)
    for folder in (opts.out_dir(exp.name), opts.cache_dir):
        clean_stray_temporaries(folder)
