"""Monolithic fluid-structure interaction for soft microfluidic devices: scenes, solver,
continuation, output and the `fsi` command line."""
