"""auvfleet science core: grammar, geometry, simulation, design and fleet optimisation.

No web, database or Ray imports live here (DESIGN.md §2).
"""
