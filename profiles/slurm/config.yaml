# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm, in requirements.lock).
#   snakemake --profile profiles/slurm [--configfile config/paper.yaml]
# Each job is one sbatch job running on a shared file system, in the venv that runs snakemake (at the same
# path on every node). On a cluster without slurmdbd (no accounting, e.g. cluster/slurm-start.sh) add
# --slurm-status-command squeue. The cluster check (make slurm-check) runs the smoke config through this
# profile on a localhost cluster.
executor: slurm
jobs: 64                       # jobs queued or running at once
latency-wait: 60               # seconds to wait for outputs written on another node to show up
retries: 1                     # one more try for a job that failed (e.g. a lost node)
rerun-incomplete: true
printshellcmds: true
keep-going: true

# The rules give their own threads (sbatch --cpus-per-task), mem_mb (--mem) and runtime (-t, minutes), sized
# from measured runs, and the timing rules (table1_time, bench_solvers) slurm_extra="--exclusive": a node of
# their own. These defaults are for a rule that gives none. Account and partition, if your cluster wants
# them, go here too (uncomment): a --default-resources on the command line would replace this whole list.
default-resources:
  mem_mb: 2000
  runtime: 30                  # minutes
  # slurm_account: ACCOUNT
  # slurm_partition: PARTITION
