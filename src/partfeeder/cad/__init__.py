"""Solid models of feeders for manufacturing (STEP) and their drawings.

``cad.occ`` holds array-level Open CASCADE helpers; ``cad.solids`` turns a
fence layout, a trap and a plate cascade into named solids that
:func:`partfeeder.io.step.write_step` writes as one assembly.  Open CASCADE
is the optional ``cad`` extra.
"""
