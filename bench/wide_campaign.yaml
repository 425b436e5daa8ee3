# A dispersion spec drawn wide (docs/reach-performance.md, "21 December, fifth session"): the
# reach solve's behaviour across vehicles far from the paper's. With the crater-field mission:
#   site_decider --map data/campaign_crater_field.yaml --dispersions bench/wide_campaign.yaml \
#                --jsonl wide.jsonl
# (about 8 minutes on two cores). Each line's reach.iterations is what the docs compare; one case
# alone with --cases K, or its vehicle with bench_grid --vehicle.
seed: 777
cases: 160
variables:
  m0: {uniform: {low: 300.0, high: 520.0}}
  m_min: {uniform: {low: 80.0, high: 200.0}}
  isp: {uniform: {low: 150.0, high: 320.0}}
  thrust_scale: {uniform: {low: 0.6, high: 1.6}}
  h0: {uniform: {low: 5000.0, high: 35000.0}}
  velocity_up: {uniform: {low: -30.0, high: 5.0}}
