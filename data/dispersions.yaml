# A dispersion campaign over the default vehicle (docs/campaigns.md):
#   site_decider --map data/campaign_crater_field.yaml --dispersions data/dispersions.yaml --cases 0-19 --jsonl out.jsonl
# Case k's draws depend only on (seed, k). Values are the scenario's vehicle units (SI).
seed: 20261215
cases: 200
variables:
  m0: {normal: {mean: 400.0, sd: 4.0}}                      # kg
  m_min: {uniform: {low: 97.0, high: 103.0}}                # kg: the dry mass, so the fuel
  isp: {truncated_normal: {mean: 200.0, sd: 3.0, low: 192.0, high: 208.0}}   # s
  thrust_scale: {normal: {mean: 1.0, sd: 0.01}}             # x td_min, td_max
  h0: {normal: {mean: 20000.0, sd: 150.0}}                  # m
  velocity_up: {normal: {mean: 0.0, sd: 0.5}}               # m/s: vertical only, so each case's reach is planar
