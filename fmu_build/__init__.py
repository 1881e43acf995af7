"""Turns a state-space torsion model into an FMU: FMI 2.0 or 3.0, co-simulation, native Model Exchange."""
