"""gantry.robustness"""
