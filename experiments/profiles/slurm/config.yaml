# A Snakemake (7.x) profile that submits every job of experiments/Snakefile to
# SLURM with sbatch; the jobs share the repository folder (a shared file
# system). Use it from the repository root after building on a login node:
#
#   snakemake -s experiments/Snakefile --profile experiments/profiles/slurm
#
# Adjust the partition (and an account with --account=...) to the cluster.
cluster: >-
  mkdir -p logs/slurm &&
  sbatch --parsable
  --partition=standard
  --cpus-per-task={threads}
  --mem={resources.mem_mb}
  --time={resources.runtime}
  --job-name=hrad-{rule}-{wildcards}
  --output=logs/slurm/{rule}-{wildcards}-%j.out
jobs: 20
latency-wait: 60
restart-times: 1
rerun-incomplete: true
printshellcmds: true
keep-going: true
default-resources:
  - mem_mb=4000
  - runtime=60
