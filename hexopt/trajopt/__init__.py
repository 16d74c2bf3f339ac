"""hexopt.trajopt."""
