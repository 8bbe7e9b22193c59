"""gantry.simulation"""
