"""The reduced-order model of a long channel: lubrication flow in each cross-section coupled
to the wall's linear response there (a plate, or an elastic strip solved once in 2D)."""
