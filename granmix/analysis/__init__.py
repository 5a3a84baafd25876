"""What the DEM data say: the suspension reference, the viscous map, friction and jamming laws, the
checks of the runs' errors and of re-runs against their originals.

``granmix.dem`` runs LAMMPS and turns its output into results and datasets; this part reads those
results and datasets and measures what they show. It depends on ``model`` and ``data`` (and on
``dem`` for the campaigns' records), never the other way round.
"""
