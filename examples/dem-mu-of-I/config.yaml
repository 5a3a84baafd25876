# The dry DEM runs at imposed pressure: a0 and tan_phi_ss from mu(I) alone.
# granmix data import-csv mu_of_I.csv --id dem-mu-of-I --columns p_star,I,mu,mu_err --preset chialvo-2012-dry --out datasets
# GRANMIX_DATA_PATH=datasets granmix calibrate config.yaml --out results && GRANMIX_DATA_PATH=datasets granmix report results --out report
name: dem-mu-of-I
datasets:
  - id: dem-mu-of-I
    quantity: mu_at_pressure
    parameters: {a0: a0_dry, tan_phi_ss: tan_phi_ss_dry}
    discrepancy: sigma_dry
parameters:
  a0_dry: {value: 0.2, min: 0.01, max: 2.0}
  tan_phi_ss_dry: {value: 0.386, min: 0.05, max: 1.5}
  sigma_dry: {value: 0.05, min: 0.0001, max: 1.0, prior: log-uniform}
sampling: {walkers: 16, steps: 2000}
