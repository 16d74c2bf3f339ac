"""hexopt.verify."""
