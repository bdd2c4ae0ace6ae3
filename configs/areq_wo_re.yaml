# AREQ-wo-RE (paper §6.1, labelled "QMIX" in fig. 3c): the attention agent without the
# randomized ensemble (N=1), UTD 3.
name: areq_wo_re
agent: attention
ensemble_size: 1
ensemble_subset: 1
mixer: qmix
state_parts: [geodesic, map]
utd: 3
t_max: 1500000
