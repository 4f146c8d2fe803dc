# The fixed experiment of `warnsim bench sweep`: 200 episodes of the searcher and a baseline.
name: bench
seed: 11
seeds: 50
scenarios:
  - ../sumo_scenarios/hard_brake/scenario.yaml
  - ../sumo_scenarios/cut_in/scenario.yaml
gaps: [13.5]
methods: [pomdp, rule_reissue]
# the settings its figures were first measured with (README, "Benchmarks"), pinned against
# warnsim's defaults (the causal predictor, the production sensors) so that they compare
# across commits
set:
  # the paper's cost-only decision rule, as this run was measured (warnsim's default adds the
  # risk bound planner.max_collision_risk: results/aeb_layer, results/robustness_tight)
  planner.max_collision_risk: null
  # the warning system alone (warnsim's default adds the independent AEB layer)
  aeb.independent: false
  planner.predictor: oracle
  sensors.preset: ideal
