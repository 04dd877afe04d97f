"""Time-dependent linear stability of the flat spreading front (paper Sec. 3)."""
