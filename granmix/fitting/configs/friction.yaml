# Friction series: one a0 per friction from granmix's own dry DEM (kind: simulated,
# protocol of granmix-dem-dry, e_n = 0.7, 1000 spheres, diameters 1 +- 5 %), each dataset's
# nu_c at the jamming point MEASURED on its own low-rate pressure (friction_series in its
# metadata) and its tan_phi_ss the measured quasi-static stress ratio. Points above nu_c at
# gammadot* < 1e-2, as in the default config. Written by granmix.pipeline.build.friction
# (frictions whose nu_J is not measured yet, or lies at or above 0.64, are left out: listed
# below). Table 1's a0 = 0.20 (mu = 0.5, monodisperse, Chialvo et al. 2012) is like for like;
# its 0.25 at mu = 1 is for Ness & Sun's bidisperse 1 : 1.4 packing and is NOT a reference for
# a0_dry_mu1 here (see the default config's a0_mu1 for that packing).
# left out: granmix-dem-dry-mu0: measured nu_J = 0.6423 [0.6406, 0.6435] at gammadot* = 0.0001,
#   at or above 0.64: no model material: the correlation length of Table 2 (its 1 / (0.64 - nu),
#   with nu_c in place of nu above nu_c) diverges at 0.64 and is negative beyond, so the model
#   has no material with nu_c >= 0.64 (eq (1) reaches 0.640 only at mu = 0); the data are
#   shipped, a0 is not calibrated on them, and nu_J and tan_phi_ss are measured without the
#   model (friction_series)
name: friction
datasets:
- id: granmix-dem-dry-mu0.1
  parameters:
    a0: a0_dry_mu0p1
  discrepancy: sigma_dry_mu0p1
  nu_above_nu_c: true
  shear_rate_star_max: 0.0099
- id: granmix-dem-dry-mu0.3
  parameters:
    a0: a0_dry_mu0p3
  discrepancy: sigma_dry_mu0p3
  nu_above_nu_c: true
  shear_rate_star_max: 0.0099
- id: granmix-dem-dry
  parameters:
    a0: a0_dry_mu0p5
  discrepancy: sigma_dry_mu0p5
  nu_above_nu_c: true
  shear_rate_star_max: 0.0099
- id: granmix-dem-dry-mu0.7
  parameters:
    a0: a0_dry_mu0p7
  discrepancy: sigma_dry_mu0p7
  nu_above_nu_c: true
  shear_rate_star_max: 0.0099
- id: granmix-dem-dry-mu1
  parameters:
    a0: a0_dry_mu1
  discrepancy: sigma_dry_mu1
  nu_above_nu_c: true
  shear_rate_star_max: 0.0099
parameters:
  a0_dry_mu0p1:
    value: 0.2
    min: 0.001
    max: 2.0
  sigma_dry_mu0p1:
    value: 0.1
    min: 0.0
    max: 3.0
    prior: normal
    prior_mean: 0.0
    prior_sd: 1.0
  a0_dry_mu0p3:
    value: 0.2
    min: 0.001
    max: 2.0
  sigma_dry_mu0p3:
    value: 0.1
    min: 0.0
    max: 3.0
    prior: normal
    prior_mean: 0.0
    prior_sd: 1.0
  a0_dry_mu0p5:
    value: 0.2
    min: 0.001
    max: 2.0
    reference: 0.2
    reference_source: Table 1, mu = 0.5, monodisperse dry (Chialvo et al. 2012)
  sigma_dry_mu0p5:
    value: 0.1
    min: 0.0
    max: 3.0
    prior: normal
    prior_mean: 0.0
    prior_sd: 1.0
  a0_dry_mu0p7:
    value: 0.2
    min: 0.001
    max: 2.0
  sigma_dry_mu0p7:
    value: 0.1
    min: 0.0
    max: 3.0
    prior: normal
    prior_mean: 0.0
    prior_sd: 1.0
  a0_dry_mu1:
    value: 0.2
    min: 0.001
    max: 2.0
  sigma_dry_mu1:
    value: 0.1
    min: 0.0
    max: 3.0
    prior: normal
    prior_mean: 0.0
    prior_sd: 1.0
sampling:
  walkers: 512
  ensembles: 4
  steps: 500
  target_ess: 10000
  until_converged: true
  max_steps: 100000
  seed: 20261213
