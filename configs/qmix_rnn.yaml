# pymarl's QMIX: FC+GRU+FC agent on the flattened observation with agent id and last action,
# RMSprop; UTD 3 as in the paper's comparisons.
name: qmix_rnn
agent: rnn
ensemble_size: 1
ensemble_subset: 1
obs_agent_id: true
obs_last_action: true
mixer: qmix
state_parts: [geodesic, map]
optimizer: rmsprop
utd: 3
t_max: 1500000
