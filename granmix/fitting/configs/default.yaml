# Default calibration (seed paper, section "Calibration"; issue 11 for the saturated terms).
#  - a0_dry from dry data above nu_c at low rate (paper: 0.20 for mu = 0.5, Chialvo et al. 2012);
#  - a0_mu1 from the dry partners of the paired runs: the same packing as the saturated
#    reference (mu = 1, bidisperse 1 : 1.4, stresses in units of the small diameter), above
#    nu_c. The like-for-like material of Table 1's a0 = 0.25, which the paper calibrated on
#    Ness & Sun's mu = 1 bidisperse runs (lubricated: our partners are dry);
#  - C_eta from paired runs: a lubricated run (ns2015, Ness & Sun's lubrication) less its dry
#    partner on the same packing. Above nu_c the model makes that difference exactly
#    C_eta eta0* gammadot* (eq (36)); in tau* itself the liquid term is below 1 % of the
#    plateau for gammadot* < 1e-2 at the paper's eta0* = 2.15e-4, so the pairs run at ten and
#    twenty times that eta0* (St = 0.47 and 0.23 at gammadot* = 1e-3).
# The data are granmix's own reproduction DEM runs (kind: simulated), not the authors' points;
# digitised points drop in by changing the dataset ids.
name: default
datasets:
  - id: granmix-dem-dry
    parameters: {a0: a0_dry}
    discrepancy: sigma_dry
    nu_above_nu_c: true
    shear_rate_star_max: 0.0099   # gammadot* < 1e-2, where the paper says the model applies
  - id: granmix-dem-bidisperse-dry
    parameters: {a0: a0_mu1}
    discrepancy: sigma_mu1
    nu_above_nu_c: true
  - id: granmix-dem-paired-ns2015-eta0.00215
    quantity: paired_difference
    parameters: {C_eta: C_eta}
    discrepancy: sigma_paired
  - id: granmix-dem-paired-ns2015-eta0.0043
    quantity: paired_difference
    parameters: {C_eta: C_eta}   # one C_eta for both liquids: the model says it does not depend on eta0*
    discrepancy: sigma_paired
# Scored with the calibrated parameters, not fitted. The Chialvo & Sundaresan (2013) tables
# (other authors' DEM, kind tabulated, no error bars) are all below jamming, where a0 does not
# enter: their materials take nu_c from eq (1) and tan_phi_ss from the appendix formula where
# Table 1 has no row for their friction.
validation:
  # the saturated reference, both liquid variants at each eta0* (issue 11)
  - {id: granmix-dem-ns2015, parameters: {a0: a0_mu1, C_eta: C_eta}}
  - {id: granmix-dem-ns2015-eta0.00215, parameters: {a0: a0_mu1, C_eta: C_eta}}
  - {id: granmix-dem-ns2015-eta2.15e-05, parameters: {a0: a0_mu1, C_eta: C_eta}}
  - {id: granmix-dem-ns2015-eta0.0043, parameters: {a0: a0_mu1, C_eta: C_eta}}
  - {id: granmix-dem-ns2015-drag, parameters: {a0: a0_mu1, C_eta: C_eta}}
  - {id: granmix-dem-ns2015-drag-eta0.00215, parameters: {a0: a0_mu1, C_eta: C_eta}}
  - {id: granmix-dem-ns2015-drag-eta2.15e-05, parameters: {a0: a0_mu1, C_eta: C_eta}}
  - {id: chialvo-sundaresan-2013-mu0-e0.7, parameters: {}}
  - {id: chialvo-sundaresan-2013-mu0-e0.8, parameters: {}}
  - {id: chialvo-sundaresan-2013-mu0-e0.9, parameters: {}}
  - {id: chialvo-sundaresan-2013-mu0-e0.95, parameters: {}}
  - {id: chialvo-sundaresan-2013-mu0-e0.99, parameters: {}}
  - {id: chialvo-sundaresan-2013-mu0.1-e0.7, parameters: {}}
  - {id: chialvo-sundaresan-2013-mu0.1-e0.8, parameters: {}}
  - {id: chialvo-sundaresan-2013-mu0.1-e0.9, parameters: {}}
  - {id: chialvo-sundaresan-2013-mu0.1-e0.95, parameters: {}}
  - {id: chialvo-sundaresan-2013-mu0.1-e0.99, parameters: {}}
  - {id: chialvo-sundaresan-2013-mu0.5-e0.7, parameters: {a0: a0_dry}}
  - {id: chialvo-sundaresan-2013-mu0.5-e0.8, parameters: {a0: a0_dry}}
  - {id: chialvo-sundaresan-2013-mu0.5-e0.9, parameters: {a0: a0_dry}}
  - {id: chialvo-sundaresan-2013-mu0.5-e0.95, parameters: {a0: a0_dry}}
  - {id: chialvo-sundaresan-2013-mu0.5-e0.99, parameters: {a0: a0_dry}}
parameters:
  a0_dry: {value: 0.2, min: 0.001, max: 2.0, reference: 0.20, reference_source: "Table 1, mu = 0.5, monodisperse dry (Chialvo et al. 2012)"}
  a0_mu1: {value: 0.25, min: 0.001, max: 2.0, reference: 0.25, reference_source: "Table 1, mu = 1, bidisperse 1 : 1.4 (Ness & Sun 2015, lubricated; ours dry), small-diameter units"}
  C_eta: {value: 247.0, min: 1.0, max: 20000.0, prior: log-uniform, reference: 247.0, reference_source: "Table 1, eq (40), Ness & Sun 2015 data above nu_c"}
  sigma_dry: {value: 0.1, min: 0.001, max: 3.0, prior: log-uniform}
  sigma_mu1: {value: 0.1, min: 0.001, max: 3.0, prior: log-uniform}
  sigma_paired: {value: 0.1, min: 0.001, max: 3.0, prior: log-uniform}
sampling:
  walkers: 32
  steps: 3000
  until_converged: true
  max_steps: 40000
  seed: 20261212
