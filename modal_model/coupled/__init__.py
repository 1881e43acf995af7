"""The coupled propellant-vehicle model: the system definition, its assembly in component coordinates, system
modes, damping, condensation, poles."""
