# trimmed resolved config of a run (test fixture for viz/run_metrics)
name: areq
seed: 0
t_max: 20000
