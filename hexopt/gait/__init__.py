"""hexopt.gait."""
