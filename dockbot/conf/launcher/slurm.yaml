# @package _global_
# Sweep jobs on a SLURM cluster (extra [sweep]: hydra-submitit-launcher), one job per sweep point:
#   python train.py -m launcher=slurm hydra.launcher.partition=cpu phase=rl seed=0,1,2,3
# Hydra submits the sweep as a job array and waits for it; logs go to <sweep dir>/.submitit/<job id>/.
# Each job runs torch on its cpus_per_task threads (dockbot.tasks.set_threads).
# A job stopped by its time limit or preemption saves a checkpoint and is requeued: SLURM signals it
# (SIGUSR2) ahead of time, dockbot writes last.pt at the next step boundary, then submitit requeues it,
# and the new start continues from its own folder (resume=auto; docs/sweeps.md, "Requeue").
defaults:
  - override /hydra/launcher: submitit_slurm

resume: auto

hydra:
  launcher:
    partition: null        # your cluster's partition (sinfo lists them); null: the cluster's default
    timeout_min: 60        # wall-clock limit of each job; the default rl preset needs a few minutes
    cpus_per_task: 2
    mem_gb: 8
    gpus_per_node: 0       # every phase trains on CPUs
    array_parallelism: 32  # at most this many jobs of the array run at once
    submitit_folder: ${hydra.sweep.dir}/.submitit/%j
    max_num_timeout: 3     # requeues of a job that reached its time limit (preemptions are requeued regardless)
