#!/usr/bin/env bash
# Stop the cluster started by cluster/slurm-start.sh: slurmd, slurmctld (by their pid files), then munged.
set -uo pipefail
DIR=${MSK_SLURM_DIR:-/tmp/msk-slurm}

stop() {  # stop NAME PIDFILE: TERM the process named in PIDFILE and wait for it to exit
    local pid
    [ -f "$2" ] || return 0
    pid=$(cat "$2")
    if kill -0 "$pid" 2>/dev/null; then
        kill "$pid"
        for _ in $(seq 30); do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
        kill -0 "$pid" 2>/dev/null && echo "slurm-stop: $1 ($pid) still running" >&2 && return 1
        echo "slurm-stop: stopped $1 ($pid)"
    fi
    rm -f "$2"
}
stop slurmd "$DIR/slurmd.pid"
stop slurmctld "$DIR/slurmctld.pid"
stop munged /run/munge/munged.pid
