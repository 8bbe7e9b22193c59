"""gantry.analysis"""
