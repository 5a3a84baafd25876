# An alternative calibration of C_eta: the Newtonian (St -> 0) limit of the model,
# tau / (eta0 gammadot) -> F_eta(nu) below nu_c (eqs (30), (34)-(35)), fitted to the published
# law of Boyer, Guazzelli & Pouliquen (2011) [kind: published-law].  The paper calibrates
# C_eta on DEM data above nu_c instead (eq (40)); comparing the two shows how well one C_eta
# serves both regimes.  nu_c is that of the Ness & Sun material (0.582).
name: boyer-newtonian
datasets:
  - id: boyer-2011-law
    quantity: relative_viscosity
    material: ness-sun-2015
    parameters: {C_eta: C_eta}
    discrepancy: sigma_boyer
parameters:
  C_eta: {value: 247.0, min: 1.0, max: 20000.0, prior: log-uniform, reference: 247.0, reference_source: "Table 1, eq (40)"}
  # the discrepancy scale: half-normal, sd 1 (Gelman 2006), as in the default config
  sigma_boyer: {value: 0.2, min: 0.0, max: 3.0, prior: normal, prior_mean: 0.0, prior_sd: 1.0}
sampling: {walkers: 512, ensembles: 4, steps: 500, target_ess: 10000, until_converged: true, max_steps: 100000,
           seed: 20261212}
