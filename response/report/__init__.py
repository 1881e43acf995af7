"""Reports and plots: the files each command writes."""
