"""The paper's experiments (Sec. IV): drivers that run brain and body, measure, and write reports and figures.

A :class:`~experiments.rig.Rig` runs one brain with one body, either in one process (fast, for tests) or as two
processes over the Zenoh bus in lockstep (as the user runs them); the experiments are written against the rig.
"""

#: Saccades of a learn-look run from naive gains, wherever one runs (``learn-look``, ``learn`` without ``--gains``,
#: the demo): learning to reach inherits every error of the saccades, and with 150 a corner node of seed 3's grid was
#: fixated 6 deg off and learned so (a target near it reached 5.3 cm off; 1.7 cm with 300).
LEARN_LOOK_SACCADES = 300
#: The most saccades one learn-look run takes: ~1.4 s of robot time each, so 100,000 is ~39 hours; more is a mistake
#: (a typed extra zero), refused before anything runs.
MAX_SACCADES = 100_000
#: The most reaches one sequence takes: 3-10 s of robot time each, so 10,000 is a day at the most (as for the
#: targets of a reach run, experiments.reach.MAX_TARGETS); more is a mistake, refused before anything runs.
MAX_REACHES = 10_000


def is_count(n) -> bool:
    """A positive integer, as a run's size or limit must be (not a bool, not a float: a NaN limit is never reached)."""
    return isinstance(n, int) and not isinstance(n, bool) and n >= 1
