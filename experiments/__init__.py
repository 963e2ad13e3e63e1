"""The paper's experiments (Sec. IV): drivers that run brain and body, measure, and write reports and figures.

A :class:`~experiments.rig.Rig` runs one brain with one body, either in one process (fast, for tests) or as two
processes over the Zenoh bus in lockstep (as the user runs them); the experiments are written against the rig.
"""
