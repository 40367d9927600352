#!/usr/bin/env bash
# Start a single-node SLURM cluster on this host (Debian's slurm-wlm): munged, slurmctld, slurmd.
# Writes /etc/slurm/slurm.conf for this machine (all its CPUs, its memory from `free`), keeps state, logs and
# pid files under $MSK_SLURM_DIR (default /tmp/msk-slurm), and waits until `sinfo` shows the node idle.
# Idempotent: a cluster already up is left as it is. Stop it with cluster/slurm-stop.sh. Needs root.
set -euo pipefail

DIR=${MSK_SLURM_DIR:-/tmp/msk-slurm}
CONF=/etc/slurm/slurm.conf
MARK="# written by msk cluster/slurm-start.sh"
TIMEOUT=${MSK_SLURM_TIMEOUT:-90}

die() { echo "slurm-start: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || die "needs root (it installs packages and starts the SLURM daemons)"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    echo "slurm-start: installing slurm-wlm and munge (apt)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

node_state() { sinfo -h -N -o %t 2>/dev/null | head -1; }
alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }
if alive "$DIR/slurmctld.pid" && alive "$DIR/slurmd.pid"; then
    case "$(node_state)" in
        idle|mix|alloc) echo "slurm-start: already running ($(sinfo -h -N -o '%N %t %c CPUs %m MB'))"; exit 0 ;;
    esac
fi

# --- munge: the key from the Debian package, or a new one
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
if [ ! -s /etc/munge/munge.key ]; then
    mungekey --create --keyfile /etc/munge/munge.key
    chown munge:munge /etc/munge/munge.key
    chmod 600 /etc/munge/munge.key
fi
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    runuser -u munge -- munged
    for _ in $(seq 20); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.5; done
    munge -n | unmunge >/dev/null || die "munged does not answer"
fi

# --- slurm.conf for this host
HOST=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(free -m | awk '/^Mem:/ {print $2}')
if [ -f "$CONF" ] && ! grep -qF "$MARK" "$CONF"; then
    die "$CONF exists and was not written by this script; move it away first"
fi
mkdir -p "$DIR/spool/slurmd" "$DIR/state" /etc/slurm
cat > "$CONF" <<CONF
$MARK
# single node, localhost: $HOST with $CPUS CPUs and $MEM_MB MB
ClusterName=msk
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CryptoType=crypto/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
DefMemPerCPU=$((MEM_MB / CPUS))   # a job that asks for no memory gets its CPUs' share
# no slurmdbd: job records come from slurmctld (kept 15 min, so squeue can report finished jobs) and from the
# job completion file, one line per finished job
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc=$DIR/jobcomp.log
MinJobAge=900
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool/slurmd
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/slurmctld.log
SlurmdLogFile=$DIR/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
SlurmctldPort=6817
SlurmdPort=6818
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=main Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF

# --- daemons (they fork into the background and write their pid files)
alive "$DIR/slurmctld.pid" || slurmctld -c   # -c: a clean start, no jobs of an earlier run of this cluster
alive "$DIR/slurmd.pid" || slurmd
for _ in $(seq "$TIMEOUT"); do
    [ "$(node_state)" = idle ] && break
    sleep 1
done
if [ "$(node_state)" != idle ]; then
    sinfo -N -l >&2 || true
    tail -20 "$DIR/slurmctld.log" "$DIR/slurmd.log" >&2 || true
    die "node not idle after ${TIMEOUT}s"
fi
echo "slurm-start: up ($(sinfo -h -N -o '%N %t %c CPUs %m MB')), state in $DIR"
