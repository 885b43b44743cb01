"""The laboratory procedure in software: shear box, specimens, servo, measurements."""
