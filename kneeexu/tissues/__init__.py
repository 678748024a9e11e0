"""Tissue laws, one module per law, named after its source. Pure numpy, internal units.

- :mod:`.blankevoort1991` — ligament bundle: quadratic toe, linear, parallel damper.
- :mod:`.hertz_contact` — Hertz contact with Adams IMPACT-style damping ramp.
- :mod:`.elastic_foundation` — linear bed-of-springs cartilage pressure (JAM).
- :mod:`.meniscus_matrix` — 6×6 stiffness between neighbouring meniscus wedges.
- :mod:`.hill_rigid_tendon` — a muscle's static force at a length (Thelen 2003 curves).
- :mod:`.param_checks` — the field-metadata checks all parameter dataclasses share.
"""
