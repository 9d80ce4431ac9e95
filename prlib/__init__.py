"""prlib: Probabilistic Policy Reuse (Fernández & Veloso, 2013), reproduced."""
__version__ = "0.1.0"
