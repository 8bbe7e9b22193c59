"""gantry.motion"""
