# trimmed resolved config of a run (test fixture for viz/run_metrics)
name: qmix_rnn
seed: 0
t_max: 20000
