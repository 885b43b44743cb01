# Default clump templates: four crushed-rock shapes with limited overlaps, after the
# study's Fig. 7 (elongated, flat, angular, bent). Member spheres as [x, y, z, radius] in
# template units; the engine scales each clump so that its union volume equals the
# parent sphere's volume. Add shapes in the config under `templates:`.
elongated:
  - [-0.60, 0.00, 0.00, 0.45]
  - [0.00, 0.00, 0.00, 0.50]
  - [0.60, 0.00, 0.00, 0.45]
flat:
  - [-0.36, -0.36, 0.00, 0.42]
  - [0.36, -0.36, 0.00, 0.42]
  - [-0.36, 0.36, 0.00, 0.42]
  - [0.36, 0.36, 0.00, 0.42]
angular:
  - [0.28, 0.28, 0.28, 0.45]
  - [0.28, -0.28, -0.28, 0.45]
  - [-0.28, 0.28, -0.28, 0.45]
  - [-0.28, -0.28, 0.28, 0.40]
bent:
  - [0.00, 0.00, 0.00, 0.50]
  - [0.65, 0.00, 0.00, 0.40]
  - [0.00, 0.65, 0.10, 0.40]
