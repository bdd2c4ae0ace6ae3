# Ablation AREQ-wo-atten (paper §6.1): fully-connected embedding in place of attention.
name: areq_wo_atten
agent: fc
ensemble_size: 4
ensemble_subset: 2
mixer: qmix
state_parts: [geodesic, map]
utd: 3
t_max: 1500000
