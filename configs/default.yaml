# Defaults for every run (DESIGN §4). Layers: this file <- scenario <- preset <- --set key=value.
# Every key a run reads is here; a preset or --set may only change keys that exist.
name: default             # preset name (run folder prefix)
scenario: default         # configs/scenarios/<name>.yaml or a YAML path
env: {}                   # scenario keys overriding the scenario file (e.g. env: {n_goals: 6})
seed: 0
device: cpu               # cpu | cuda

# Agent network (DESIGN §3)
agent: attention          # attention | fc | rnn
embed_dim: 64             # width d of the observation embeddings
ensemble_size: 4          # N: ensemble members (= attention heads for `attention`)
ensemble_subset: 2        # M: members drawn per agent for the in-target minimisation (eq. 6)
rnn_hidden_dim: 64        # per-member FC and GRU width
obs_agent_id: false       # append a one-hot agent id to the observation
obs_last_action: false    # append the one-hot previous action
agent_map_goals: false    # attention/fc: draw the local goals as a third channel of the local-map CNN's input (not in the paper)

# Mixer (DESIGN §3)
mixer: qmix               # qmix | vdn | qplex
state_parts: [geodesic, map]
mixing_embed_dim: 32      # QMIX mixing width
hypernet_embed: 64        # QMIX/QPLEX hypernetwork hidden width
qplex_num_kernel: 4       # QPLEX attention kernels for the advantage weights

# Learning (DESIGN §4; paper eq. 5-7)
gamma: 0.99
optimizer: adam           # adam | rmsprop
lr: 0.0005
optim_alpha: 0.99         # RMSprop smoothing
optim_eps: 0.00001        # RMSprop/Adam epsilon
grad_norm_clip: 10.0
target_update_interval: 200   # hard target update every this many gradient updates
double_q: false               # pymarl's double Q (off: the paper's eq. 5-6)
td_lambda: 0.0                # TD(lambda) targets, pymarl2's td_lambda (0: the paper's one-step eq. 5)
pack_episodes: true           # compute only the steps of episodes still running (same update; DESIGN §6)
nan_policy: stop              # non-finite loss/grad norm: stop (exit 3, no parameter touched) | skip_update

# Replay and schedule
buffer_size: 5000         # episodes
batch_size: 32            # episodes per gradient update
batch_size_run: 8         # envs collecting in parallel
utd: 3                    # gradient updates per collection round (update-to-data ratio G)
t_max: 1500000            # env steps (summed over envs)
epsilon_start: 1.0
epsilon_finish: 0.05
epsilon_anneal_time: 50000

# Evaluation, logging, checkpoints
test_interval: 10000      # env steps between evaluations
test_nepisode: 32         # greedy test episodes per evaluation (fixed, unseen seeds)
final_test_nepisode: 512  # after training: the final policy on this many test episodes -> final_eval.json (0: skip)
stop_success: 0           # end training at the first evaluation with at least this test success (0: off)
log_interval: 10000       # env steps between progress lines
save_interval: 100000     # env steps between checkpoints (0: only the final one)
save_buffer: false        # include the replay buffer in checkpoints (only the newest checkpoint keeps it)
keep_checkpoints: 0       # complete checkpoints kept, newest first (0: all; eval --all-checkpoints needs them)
plot_curves: true         # redraw curves.png (gnuplot) in the run folder after each evaluation
results_dir: results

# Threads (DESIGN §6)
torch_threads: 1          # LibTorch intra-op threads (OpenMP)
blas_threads: 0           # OpenBLAS threads for the GEMMs (0: automatic, OpenBLAS's own default while no other process loads the cores, else 1; docs/training.md)
env_threads: 1            # EnvPool worker threads
