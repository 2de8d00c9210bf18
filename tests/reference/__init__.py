"""Independent reference calculations for validating ``tlp_env`` (numpy/scipy only)."""
