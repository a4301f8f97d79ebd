"""The simulation floor: controllers' ``init``/``step`` protocol, closed-loop rollouts of
each plant kind, and the walking push test. Between ``control`` and ``scenarios``."""
