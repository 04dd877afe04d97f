"""Plots that read results; they never recompute physics."""
