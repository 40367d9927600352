# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm: pip install -e '.[cluster]').
#   snakemake --profile profiles/slurm [--configfile config/paper.yaml]
# Each job is one sbatch job running on a shared file system. Set your account and partition here or on the
# command line (--default-resources slurm_account=ACCOUNT slurm_partition=PARTITION) if your cluster wants them.
# On a cluster without slurmdbd (no accounting, e.g. cluster/slurm-start.sh) add --slurm-status-command squeue.
# The cluster check (make slurm-check) runs the smoke config through this profile on a localhost cluster.
executor: slurm
jobs: 64                       # jobs queued or running at once
latency-wait: 60               # seconds to wait for outputs written on another node to show up
retries: 1                     # one more try for a job that failed (node loss, time limit)
rerun-incomplete: true
printshellcmds: true
keep-going: true

default-resources:
  mem_mb: 2000
  runtime: 30                  # minutes (sbatch -t)
# CPUs per job (sbatch --cpus-per-task) are the rule's threads: 1 unless a rule says more (one BLAS thread each)

# The heavy rules, by name. Kernels on 28K-53K meshes near t_max take up to a minute with solver=auto and up
# to a few minutes with the whole-mesh QP; Table 1 and the descriptor families are sharded, one job per mesh
# and per (mesh, descriptor kind), so these limits are per shard. Memory: a whole-mesh Clarabel solve on 53K
# vertices peaks at a few GB.
set-resources:
  kernel:
    mem_mb: 4000
    runtime: 60
  limits:
    mem_mb: 4000
    runtime: 60
  solver_agreement:
    mem_mb: 4000
    runtime: 60
  support_growth:
    runtime: 60
  table1_time:                 # rules/timing.smk: every Table 1 method on one mesh, one job per mesh
    mem_mb: 8000
    runtime: 180
  bench_solvers:
    mem_mb: 8000
    runtime: 120
  app_descriptors:             # rules/applications.smk: one descriptor family per (shape, kind)
    mem_mb: 4000
    runtime: 60
  app_correspondence:          # exact geodesics (potpourri3d) for the error of every map
    mem_mb: 4000
    runtime: 60
  robustness_variant:          # rules/robustness.smk: one variant of one experiment, one job each
    mem_mb: 4000
    runtime: 60
