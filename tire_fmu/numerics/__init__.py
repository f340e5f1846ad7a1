"""Numerical plumbing shared by the roads and the physics: numba compilation with a content-keyed cache
(:mod:`._jit`) and small numeric CSV readers (:mod:`.csvdata`).  Knows nothing of tires."""
