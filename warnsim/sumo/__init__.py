"""The SUMO adapter: the only package of warnsim that imports libsumo or TraCI.

``world`` (:class:`~warnsim.sumo.world.SumoWorld`: one episode's simulation and its scene),
``shared`` (the simulation a process keeps between episodes), ``launch`` (the binaries, the
options, a TraCI process), ``routes`` (the vehicles' XML and the route frame), ``network``
(a SUMO configuration's road, read with sumolib) and ``check`` (SUMO's own verdict on a
scenario's traffic, asked at load time). Nothing is imported here, so that the scenario
schema can read a road without starting the adapter.
"""
