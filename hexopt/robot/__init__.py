"""hexopt.robot."""
