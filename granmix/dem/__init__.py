"""granmix.dem: reference DEM data made with LAMMPS, following the published protocols.

``protocols`` (the input decks), ``plan`` (campaign plans and their files), ``runner`` (running
points: processes, locks, stops, executors), ``logs`` (reading a point's work folder), ``reduce``
(time series to means and errors), ``records`` and ``collect`` (results to datasets), and the
analyses ``suspension``, ``paired``, ``friction`` and ``lubrication_checks``.
"""
