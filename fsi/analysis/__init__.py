"""Analyses of measurements that feed a scene (nanoindentation)."""
