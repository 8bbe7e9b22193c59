"""H-infinity synthesis: generalized plants, LMI (LTI and LPV) and Riccati."""
