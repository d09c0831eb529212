# A Snakemake 7 profile that runs the jobs of a dupin sweep on a Slurm cluster through Snakemake's
# generic cluster interface (--cluster, --jobs, ...: every key is a long command-line option of
# `snakemake`). Not tested here (no cluster): edit the partition and limits to your site.
#   dupin sweep MANIFEST.json -o DIR --profile tools/sweep/profiles/slurm
#   or: cd DIR && snakemake --profile /path/to/tools/sweep/profiles/slurm
# DIR and the dupin program (its absolute path is in DIR/cases/*/case.json) must be visible on the
# compute nodes (a shared file system). `all` and `collect` run on the submitting host (localrules in
# the Snakefile), so matplotlib is needed there only.
cluster: "mkdir -p logs/slurm && sbatch --parsable --partition=normal --cpus-per-task={threads} --mem={resources.mem_mb} --time={resources.runtime} --job-name=dupin-{rule}-{wildcards.case} --output=logs/slurm/{rule}-{wildcards.case}-%j.out"
jobs: 100                 # jobs in the queue at once
latency-wait: 60          # seconds to wait for result.json to appear on the shared file system
max-jobs-per-second: 10
restart-times: 1          # resubmit a job once (a node failure); dupin's own failures are results, not job failures
keep-going: true
rerun-incomplete: true
printshellcmds: true
