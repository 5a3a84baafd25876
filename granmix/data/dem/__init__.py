"""Reference DEM data made with LAMMPS, following the published protocols (see protocols.py)."""
