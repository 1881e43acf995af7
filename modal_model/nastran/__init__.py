"""NASTRAN bulk data: the card format (:mod:`.bulk`), a vehicle's torsion stick read from a deck
(:mod:`.stick`) and the torsion constants of beam sections (:mod:`.sections`). The coupled model goes back
out as a deck from :mod:`response.nastran_export`."""
