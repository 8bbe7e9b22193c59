"""gantry: L2-gain (H-infinity) control of a flexible gantry-robot beam.

A reproduction of J. M. Rieber, *L2-Gain Based Control of a Flexible
Parameter-Varying Robot Link* (Diplomarbeit, Stuttgart / Georgia Tech, 2001),
referred to throughout the docstrings as "the thesis"; equation numbers such as
``(2.17)`` refer to it.
"""

__version__ = "0.1.0"
