"""gantry.controllers"""
