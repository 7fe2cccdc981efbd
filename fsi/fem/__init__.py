"""Finite-element tools every room uses: spaces and measures, Dirichlet conditions and
boundary indicators, inflow profiles, submeshes."""
