"""hexopt.learning."""
