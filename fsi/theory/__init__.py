"""Closed forms and published values: what the solver uses (rigid-duct flow) and what it is
checked against."""
