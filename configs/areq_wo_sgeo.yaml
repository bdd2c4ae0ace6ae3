# Ablation AREQ-wo-s-geo (paper §6.1): the mixer sees only s_map.
name: areq_wo_sgeo
agent: attention
ensemble_size: 4
ensemble_subset: 2
mixer: qmix
state_parts: [map]
utd: 3
t_max: 1500000
