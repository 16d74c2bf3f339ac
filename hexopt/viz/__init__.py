"""hexopt.viz."""
