"""NASTRAN bulk data: a vehicle's torsion stick read from a deck (:mod:`.bulk`, :mod:`.stick`)."""
