"""The brain as an FMU (FMI 2.0 via pythonfmu, FMI 3.0 via pythonfmu3)."""
