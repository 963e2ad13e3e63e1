"""lookreach: neural-dynamic robot control that learns to look, then learns to reach.

The distribution's own package holds what every part shares: the plain-data interfaces between brain and body
(:mod:`lookreach.interfaces`) and the command-line front end (:mod:`lookreach.cli`).
"""

__version__ = "0.1.0"
