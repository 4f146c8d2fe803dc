# The example method (headway.py, a plug-in named by its file) beside built-in methods, on
# the paper's two scenarios. `warnsim sweep examples/experiment.yaml --out out/examples`.
name: examples
seed: 11
seeds: 10
scenarios:
  - ../sumo_scenarios/hard_brake/scenario.yaml
  - ../sumo_scenarios/cut_in/scenario.yaml
gaps: [13.5, 18.5]
methods: [none, ttc, pomdp, headway.py:HeadwayWarning]
set:
  estimator.initial_belief: {blind: 0.99, safe: 0.01}
