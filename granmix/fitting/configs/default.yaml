# Default calibration (seed paper, section "Calibration").
#  - a0_dry from dry data above nu_c at low rate (paper: 0.20 for mu = 0.5, Chialvo et al. 2012);
#  - a0_mu1 from the dry partners of the paired runs: the same packing as the saturated
#    reference (mu = 1, bidisperse 1 : 1.4), above nu_c, stresses in units of the small diameter
#    (also printed in units of the mean diameter, 1.2 times the small one). Table 1's a0 = 0.25
#    comes from Ness & Sun's lubricated runs; ours are dry partners, so the like-for-like
#    comparison is with a lubricated plateau, not this one (see docs/dem.md);
#  - C_eta by secant, one value per liquid: a lubricated run (ns2015, Ness & Sun's lubrication)
#    less its dry partner on the same packing, which eq (36) makes C_eta eta0* gammadot* above
#    nu_c, at ten and twenty times the paper's eta0* (the only eta0* where one rate resolves the
#    difference). The model says one C_eta for every eta0*; the data are allowed to disagree, and
#    the two are pooled only by the hierarchical model of the c_eta section, with its test.
#    The residual is in ln of the difference (every pair used is resolved), and the seeds of a
#    condition are averaged first, so that a condition counts once;
#  - the c_eta section: the paper's own estimator, eq (40), on lubricated runs at the paper's
#    eta0* = 2.15e-4 (slopes of tau* against gammadot* per nu), the only result that is compared
#    with Table 1's 247.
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
    parameters: {C_eta: C_eta_x10}
    discrepancy: sigma_paired_x10
    nu_above_nu_c: true
    residual: ln
    combine_seeds: true
  - id: granmix-dem-paired-ns2015-eta0.0043
    quantity: paired_difference
    parameters: {C_eta: C_eta_x20}
    discrepancy: sigma_paired_x20
    nu_above_nu_c: true
    residual: ln
    combine_seeds: true
c_eta:
  # dry: the lubricated runs' dry partners, to take eq (40) apart (the liquid's own slope, and the
  # model's granular-slope error, which the paper's estimator carries)
  eq40: {lubricated: granmix-dem-eq40-ns2015, paired: granmix-dem-eq40-paired-ns2015,
         dry: granmix-dem-eq40-bidisperse-dry}
  # the headline: the liquid's measured slope at the paper's eta0*, over the C_eta campaign's pairs
  # (protocol 6) and the slope campaign's (protocol 7, the corrected lubrication; new packings up to
  # gammadot* = 9e-3, and 9e-3 on the first campaign's packings): each on its own, then together
  liquid_slope: [granmix-dem-eq40-paired-ns2015, granmix-dem-ceta-slope-paired-ns2015]
  # every hierarchical pooling is shown under these caps of its spread prior, side by side
  spread_caps: [250, 1000, 10000]
  # the shipped pairs and the C_eta campaign's pairs of the same liquids (more seeds of nu = 0.60;
  # halving the time step moved tau* by less than its error there, so both time steps count)
  secant: [granmix-dem-paired-ns2015-eta0.00215, granmix-dem-paired-ns2015-eta0.0043,
           "granmix-dem-ceta-paired-ns2015[eta0_star=0.00215]", "granmix-dem-ceta-paired-ns2015[eta0_star=0.0043]"]
  # the eta0* ladder above nu_c: tau*_lub - tau*_dry = Y + A Sigma^n over every pair of this liquid
  # (one minimum gap), Sigma = eta0* gammadot* varied through the rate and through eta0*
  ladder: [granmix-dem-eq40-paired-ns2015, granmix-dem-ceta-slope-paired-ns2015,
           granmix-dem-paired-ns2015-eta0.00215, granmix-dem-paired-ns2015-eta0.0043,
           granmix-dem-ceta-paired-ns2015]   # the ladder's five liquids, one row each in its eta0_star column
  reference: 247.0
  reference_source: "Table 1, eq (40) on Ness & Sun 2015 data above nu_c at eta0* = 2.15e-4"
  checks: granmix-dem-ceta-ns2015   # the time-step and h_min checks of the campaign
# The paper's model against the rheologies a user would pick instead, each calibrated on the same
# points and ranked by PSIS-LOO (granmix.fitting.rheology_comparison; needs ArviZ). "flowing":
# the points below nu_c, where the alternatives have a branch; "all" adds the solid-like ones.
compare:
  sets: [flowing]
  groups:
    - name: dry
      datasets: [granmix-dem-dry]
      rheologies: [paper, boyer-trulsson, mu-I]
    # the faithful saturated reference at every eta0*, and the viscous map (one dataset, its eta0* per
    # row: St from 0.05 to 50 at controlled softness)
    - name: saturated
      datasets: [granmix-dem-ns2015, granmix-dem-ns2015-eta2.15e-05, granmix-dem-ns2015-eta0.00215,
                 granmix-dem-ns2015-eta0.0043, granmix-dem-eq40-ns2015, granmix-dem-viscous-ns2015]
      rheologies: [paper, boyer-trulsson, boyer]
  # each fit: 4 independent ensembles, run until every parameter has 1000 effective samples (what
  # PSIS-LOO needs), R-hat <= 1.01 over the ensembles and the kept chain >= 20 tau (granmix.stats.ensemble)
  sampling: {seed: 1, max_steps: 100000, target_ess: 1000}
# Scored with the calibrated parameters, not fitted. The Chialvo & Sundaresan (2013) tables
# (other authors' DEM, kind tabulated, no error bars) are all below jamming, where a0 does not
# enter: their materials take nu_c from eq (1) and tan_phi_ss from the appendix formula where
# Table 1 has no row for their friction.
validation:
  # the saturated reference, both liquid variants at each eta0*
  # the liquids at 2.15e-3 and 4.3e-3 with their own secant C_eta; the others with Table 1's 247
  - {id: granmix-dem-ns2015, parameters: {a0: a0_mu1}, note: "C_eta = 247 (Table 1)"}
  - {id: granmix-dem-ns2015-eta0.00215, parameters: {a0: a0_mu1, C_eta: C_eta_x10}}
  - {id: granmix-dem-ns2015-eta2.15e-05, parameters: {a0: a0_mu1}, note: "C_eta = 247 (Table 1)"}
  - {id: granmix-dem-ns2015-eta0.0043, parameters: {a0: a0_mu1, C_eta: C_eta_x20}}
  - {id: granmix-dem-ns2015-drag, parameters: {a0: a0_mu1}, note: "C_eta = 247 (Table 1)"}
  - {id: granmix-dem-ns2015-drag-eta0.00215, parameters: {a0: a0_mu1, C_eta: C_eta_x10}}
  - {id: granmix-dem-ns2015-drag-eta2.15e-05, parameters: {a0: a0_mu1}, note: "C_eta = 247 (Table 1)"}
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
  # Table 1's 0.25 is from lubricated runs: not compared with these dry partners (see the header)
  a0_mu1: {value: 0.25, min: 0.001, max: 2.0, also_in: {mean-diameter units: 1.2}}
  # secant C_eta at ten and twenty times the paper's eta0*: not the paper's estimator, so not
  # compared with its 247 (that is the c_eta section's eq (40) at the paper's eta0*)
  C_eta_x10: {value: 1000.0, min: 1.0, max: 20000.0, prior: log-uniform,
              meaning: "the secant (tau_lub - tau_dry) / (eta0* gammadot*) at ten times the paper's eta0*, not Table 1's C_eta (the c_eta section's headline is the liquid's slope at the paper's eta0*)"}
  C_eta_x20: {value: 700.0, min: 1.0, max: 20000.0, prior: log-uniform,
              meaning: "the secant at twenty times the paper's eta0*, not Table 1's C_eta"}
  # the discrepancy scales (in their residuals' units): half-normal, sd 1 (Gelman 2006 for scales).
  # Log-uniform down to 0.001 put the paired scales, which three conditions per liquid bound only from
  # above, on a plateau the data cannot tell from zero: it narrowed C_eta by the choice of that bound
  # (with log-uniform priors the exact 95 % interval of C_eta_x10 was [733, 1473] on the data of 2026-12-21, about
  # 0.6 times the width it has now) and the chain never settled (100000 steps, tau +16 %)
  sigma_dry: {value: 0.1, min: 0.0, max: 3.0, prior: normal, prior_mean: 0.0, prior_sd: 1.0}
  sigma_mu1: {value: 0.1, min: 0.0, max: 3.0, prior: normal, prior_mean: 0.0, prior_sd: 1.0}
  sigma_paired_x10: {value: 0.1, min: 0.0, max: 3.0, prior: normal, prior_mean: 0.0, prior_sd: 1.0}
  sigma_paired_x20: {value: 0.1, min: 0.0, max: 3.0, prior: normal, prior_mean: 0.0, prior_sd: 1.0}
# no dataset links two of the four pairs (a0, its sigma) and (C_eta, its sigma): each pair is moved
# apart (blocks: auto, the stretch move made in each pair on its own), with tau of 30 to 60 steps;
# moved jointly, all eight had tau of 110 to 290. Four independent ensembles of 128 walkers (a step
# costs about the same for 64 walkers as for 512: one vectorised call each half-step) run
# until every parameter has 10000 effective samples (what stable 95 % HDI ends need: Kruschke 2014,
# DBDA2 7.5.2; at 4000 the heavy upper tail of C_eta_x10 moved by 5 % between seeds) and R-hat <= 1.01
# (granmix.stats.ensemble). tests/reports/test_report.py checks the sampled C_eta quantiles against
# the exact marginal on a grid
sampling:
  walkers: 512
  ensembles: 4
  steps: 500
  target_ess: 10000
  until_converged: true
  max_steps: 100000
  seed: 20261212
