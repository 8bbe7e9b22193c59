"""gantry.model"""
