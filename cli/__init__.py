"""gantry command-line interface (thin layer over the gantry library)."""
