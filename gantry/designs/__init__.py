"""gantry.designs"""
