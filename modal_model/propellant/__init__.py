"""The propellant: shear modes of a hollow cylinder, their asymptotics, the quasi-elastic law, the Prony
series, and the laws as types (laws/)."""
