"""Turns a state-space torsion model into an FMI 2.0 co-simulation FMU."""
