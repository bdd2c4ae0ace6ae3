# AREQ with TD(lambda) targets (not in the paper): the `areq` preset with pymarl2's lambda-returns,
# lambda = 0.6, through the AREQ bootstrap value (docs/training.md). The best setting measured
# here: docs/results.md, session 7.
name: areq_tdl
agent: attention
ensemble_size: 4
ensemble_subset: 2
mixer: qmix
state_parts: [geodesic, map]
utd: 3
td_lambda: 0.6
t_max: 1500000
