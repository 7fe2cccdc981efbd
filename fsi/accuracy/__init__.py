"""Accuracy: how good a result is and how to make it good enough - the discretisation error
estimate of every run, refinement to a target error, and scene parameters fitted to
measurements with their confidence intervals."""
