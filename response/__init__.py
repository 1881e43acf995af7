"""Inputs, runs, frequency responses, plots, reports, and the ``lvtorsion`` command line."""
