# A wide dispersion spec of moving landers (docs/moving-lander.md, "A wide campaign of moving
# landers"): the footprint and its outcomes across horizontal velocities of up to 57 m/s in every
# direction, altitudes of 8-32 km and fuel of 210-390 kg. With the bundled moving-lander mission
# (its footprint tolerance 1e-3):
#   site_decider --map data/moving_lander.yaml --dispersions bench/moving_campaign.yaml \
#                --jsonl moving.jsonl
# (about 15 minutes on two cores). One case alone with --cases K.
seed: 4242
cases: 48
variables:
  m0: {uniform: {low: 340.0, high: 480.0}}
  m_min: {uniform: {low: 90.0, high: 130.0}}
  h0: {uniform: {low: 8000.0, high: 32000.0}}
  velocity_east: {uniform: {low: -40.0, high: 40.0}}
  velocity_north: {uniform: {low: -40.0, high: 40.0}}
  velocity_up: {uniform: {low: -20.0, high: 5.0}}
