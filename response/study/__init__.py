"""Dispersion studies: variations, samples on Dask, saved parts, their report."""
