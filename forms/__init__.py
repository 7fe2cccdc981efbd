"""Pure-UFL weak forms: kinematics, ALE fluid, hyperelastic solids, loads, mesh motion."""
