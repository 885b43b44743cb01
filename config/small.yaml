# A tiny campaign for CI and smoke tests (a couple of minutes on 2 cores): a 0.10 m box,
# small soft particles (large time step), short shearing, 2 gradations, 2 stresses, 2 stiffnesses.
# Run it with: snakemake --cores 2 --configfile config/small.yaml
gradations:
  A: {d_min: 0.018, d_max: 0.024}
  B: {d_min: 0.022, d_max: 0.028}
specimen:
  box: {length: 0.10, width: 0.10, height: 0.08, wing_length: 0.012}
  # a box 4 diameters wide is loose along its walls: frictionless clumps jam near porosity
  # 0.445 there, so the smoke test targets 0.453 instead of the study's 0.434
  dry_density: 1450.0
  preparation_stress_kpa: 25.0  # at most the lowest test stress
contact:
  stiffness: 1.0e+6
test:
  normal_stresses_kpa: [25, 50]
  max_shear_strain: 0.06
  snapshot_strains: [0.0, 0.015, 0.03]
  shear_velocity: 0.05
  max_inertial_number: null  # a smoke test: too fast to be quasi-static, and stamped so
  output_interval_strain: 0.002
calibration:
  gradation: A
  stiffnesses: [1.0e+6, 3.0e+6]
campaign:
  gradations: [A, B]
  stiffness: 1.0e+6
  replicates: 1
