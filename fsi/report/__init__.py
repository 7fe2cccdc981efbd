"""Report out: observables in SI units, forces, files on disk, pictures."""
