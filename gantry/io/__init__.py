"""Input/output: experiment files, result files, MCAP logs."""
