"""The applications on top of the library (``arm6r_gym.apps``): the ``arm6r`` command line,
the PyBullet GUI, the demo video, the reproduction of the source's figures and tables, and
the benchmarks. Nothing below this layer imports from it."""
