"""The closed loop: DS coordination + VIC insertion on the bimanual sim, a detector in the loop.

Above ``sim`` (the physics it drives) and ``models`` (the detectors it streams); below
``benchmarks``. ``config`` (the hydra schema), ``detector``, ``trial`` (one episode),
``episode`` (its files), ``report`` (summaries, tables), ``figures``, ``app`` (jobs, sweeps).
"""
