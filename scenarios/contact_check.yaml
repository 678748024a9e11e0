# Contact check on the generated default knee: tibia (and patella) pushed onto the fixed femur.
# Parameters from the source model (source-model.md, "Knee"): Hertz k = 327 N/mm^2.07,
# n = 2.07, B = 5 N*s/mm for cartilage; menisci-cartilage k = 19, n = 3.37, B = 0.1.
name: contact_check
description: Tibiofemoral and patellofemoral contact force versus approach at several flexion angles.
geometry:
  knee: default
  sdf_spacing: 0.5 mm
  sdf_margin: 3 mm
contacts:
  tibiofemoral:
    sdf_surface: femur_cartilage
    point_surface: tibia_cartilage
    mode: patch
    law: {name: hertz, stiffness: 327 N/mm^2.07, exponent: 2.07, damping_max: 5 N*s/mm, damping_depth: 0.1 mm}
  tibiofemoral_foundation:
    sdf_surface: femur_cartilage
    point_surface: tibia_cartilage
    mode: elastic_foundation
    law: {name: elastic_foundation, youngs_modulus: 5 MPa, poissons_ratio: 0.45, thickness: 3 mm}
  patellofemoral:
    sdf_surface: femur_cartilage
    point_surface: patella_cartilage
    mode: element
    law: {name: hertz, stiffness: 327 N/mm^2.07, exponent: 2.07, damping_max: 5 N*s/mm, damping_depth: 0.1 mm}
experiment:
  kind: contact_check
  approach: [0, 0.1 mm, 0.2 mm, 0.3 mm, 0.4 mm, 0.5 mm, 0.6 mm, 0.8 mm, 1.0 mm]
  flexion_angles: [0 deg, 30 deg, 60 deg, 90 deg]
