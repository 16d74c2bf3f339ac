"""hexopt.features."""
