# Laboratory reference: large-scale direct shear tests on crushed granite (Qinghai-Tibet
# Railway ballast), 0.30 x 0.30 m box, dry density 1.5 g/cm3, sheared at 2 mm/min.
# The study publishes no raw curves: these are FITTED or quoted summary values, not
# measurements. rockshear uses them wherever no user laboratory curves are given.
source:
  title: Macro- and micro-mechanical characteristics of crushed rock aggregate subjected to direct shearing
  journal: Transportation Geotechnics
  year: 2014
  doi: 10.1016/j.trgeo.2014.07.007
kind: fitted  # not raw measurements
normal_stress_range_kpa: [50, 200]  # the fits hold over the tested stresses only
envelopes:  # eq. (1): tau_f = a * sigma_n ** b, both in kPa; R^2 as published
  A: {a: 5.211, b: 0.757, r_squared: 0.996, particle_size_cm: [2.5, 3.5]}
  B: {a: 7.274, b: 0.713, r_squared: 0.967, particle_size_cm: [3.5, 4.5]}
  C: {a: 6.654, b: 0.778, r_squared: 0.993, particle_size_cm: [4.5, 5.5]}
dilation_at_200kpa:  # quoted in the text on the vertical displacement curves (Fig. 6)
  normal_stress_kpa: 200
  max_compression_mm: {A: 0.88, B: 1.21, C: 2.01}
  critical_shear_strain_percent: {A: 3.2, B: 3.6, C: 9.1}
