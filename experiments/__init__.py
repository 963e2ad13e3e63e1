"""The paper's experiments (Sec. IV): drivers that run brain and body, measure, and write reports and figures.

A :class:`~experiments.rig.Rig` runs one brain with one body, either in one process (fast, for tests) or as two
processes over the Zenoh bus in lockstep (as the user runs them); the experiments are written against the rig.
"""

#: Saccades of a learn-look run from naive gains, wherever one runs (``learn-look``, ``learn`` without ``--gains``,
#: the demo): learning to reach inherits every error of the saccades, and with 150 a corner node of seed 3's grid was
#: fixated 6 deg off and learned so (a target near it reached 5.3 cm off; 1.7 cm with 300).
LEARN_LOOK_SACCADES = 300
