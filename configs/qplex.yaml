# QPLEX (paper §6.2): duplex dueling mixer (dmaq_general) on the attention agent, N=1, UTD 3.
name: qplex
agent: attention
ensemble_size: 1
ensemble_subset: 1
mixer: qplex
state_parts: [geodesic, map]
utd: 3
t_max: 1500000
