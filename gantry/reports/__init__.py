"""gantry.reports"""
