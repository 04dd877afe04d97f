"""Numerical building blocks independent of the physics: stable special functions,
divided differences, Chebyshev collocation, mapped spectral solvers."""
