"""The grain's component models: the slices' fixed-interface basis, the continuum, the 3-D solid, bore
shapes, FE forms, the radial FE reference."""
