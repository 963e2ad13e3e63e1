"""The neural-dynamic brain: the DNF engine (brain.dnf) and the paper's architecture built from it."""
