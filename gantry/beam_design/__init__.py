"""gantry.beam_design"""
