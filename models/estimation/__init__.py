"""State and parameter estimation of the barn (the twin learning the barn it controls)."""
