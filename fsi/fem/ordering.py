"""The order UFL gives Constants, made independent of how many exist.

UFL sorts the operands of a sum or a product as it builds them. Coefficients it orders by
their count, but two Constants by their repr, which holds the count as a string: Constant 15
sorts before Constant 2, Constant 20 after Constant 33. The same form built twice in one
process (an error estimate's coarse mesh, a sweep of a mesh key, a refinement to a target
error, a test session) then has a different signature wherever its Constants' counts straddle
a power of ten, and the JIT compiles it again: the paper scene's residual and Jacobian 2.5 s
more for the coarse mesh of its error estimate, the 3D valve's 13 s on its second build
(measured with an empty JIT cache). Ordered by count, Constants sort in the order a scene's
build creates them, which is the same on every build.
"""

import ufl
import ufl.sorting


def _cmp_count(a, b) -> int:
    return (a._count > b._count) - (a._count < b._count)


def order_constants_by_count() -> None:
    """Sort Constants by their count (as UFL sorts Coefficients), unless UFL already has a
    rule of its own for them."""
    ufl.sorting._terminal_cmps.setdefault(ufl.Constant._ufl_typecode_, _cmp_count)
