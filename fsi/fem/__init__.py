"""Finite-element tools every room uses: spaces and measures, Dirichlet conditions and
boundary indicators, inflow profiles, submeshes."""

from fsi.fem.ordering import order_constants_by_count

# Before any form is built: a form's signature must not depend on what was built before it.
order_constants_by_count()
