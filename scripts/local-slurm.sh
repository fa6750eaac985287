#!/usr/bin/env bash
# A one-node Slurm on this machine, to run and test the workflow's Slurm profile
# (profiles/slurm) without a cluster. Debian's slurm-wlm and munge, run as root.
#
#   bash scripts/local-slurm.sh start    install when missing, configure, start, wait for idle
#   bash scripts/local-slurm.sh status   daemons and node state; exit 0 when the node is up
#   bash scripts/local-slurm.sh stop     stop the daemons (state and logs are kept)
#
# Everything the script writes lives under FRACPACK_SLURM_DIR (default
# /var/lib/fracpack-slurm): slurm.conf, its own munge key and socket, spool, state, logs
# and the job completion log (log/jobcomp.txt, one line per finished job). The only file
# outside it is the link /etc/slurm/slurm.conf -> that slurm.conf, so that sbatch, squeue
# and sinfo find the cluster without SLURM_CONF; an /etc/slurm/slurm.conf that is not
# this link is never touched (the script refuses to start). Both start and stop are
# safe to repeat. Accounting storage is none (no slurmdbd): sacct does not answer, so the
# profile queries job states with squeue, and MinJobAge keeps finished jobs visible to it.
set -euo pipefail

DIR=${FRACPACK_SLURM_DIR:-/var/lib/fracpack-slurm}
CONF=$DIR/slurm.conf
SYSTEM_CONF=/etc/slurm/slurm.conf
MUNGE_SOCKET=$DIR/munge/munge.socket
START_TIMEOUT=${FRACPACK_SLURM_TIMEOUT:-90}   # seconds until the node must be idle

die() {
    echo "local-slurm: FAILED: $*" >&2
    exit 1
}

say() { echo "local-slurm: $*"; }

# pid of daemon $1 from its pid file when that process is alive and is that daemon
# (a pid file left by a killed daemon may name a zombie or, later, another process)
alive_pid() {
    local name=$1 pid state
    [[ -s $DIR/run/$name.pid ]] || return 1
    pid=$(<"$DIR/run/$name.pid")
    [[ $pid =~ ^[0-9]+$ && -r /proc/$pid/stat ]] || return 1
    [[ $(cat "/proc/$pid/comm" 2>/dev/null) == "$name" ]] || return 1
    state=$(sed 's/^.*) //' "/proc/$pid/stat" | cut -d' ' -f1)
    [[ $state != Z ]] && echo "$pid"
}

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
        command -v sinfo >/dev/null && command -v munged >/dev/null; then
        return
    fi
    [[ $(id -u) == 0 ]] || die "slurm-wlm and munge are missing and installing them needs root"
    say "installing slurm-wlm and munge (Debian)"
    apt-get update -qq || die "apt-get update failed"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        slurm-wlm munge >"$DIR/log/apt.log" 2>&1 ||
        die "apt-get install slurm-wlm munge failed ($DIR/log/apt.log):" \
            "$(tail -3 "$DIR/log/apt.log")"
}

link_system_conf() {
    mkdir -p "$(dirname "$SYSTEM_CONF")"
    if [[ -L $SYSTEM_CONF && $(readlink "$SYSTEM_CONF") == "$CONF" ]]; then
        return
    fi
    if [[ -e $SYSTEM_CONF || -L $SYSTEM_CONF ]]; then
        die "$SYSTEM_CONF exists and is not this script's (a link to $CONF); not touching it"
    fi
    ln -s "$CONF" "$SYSTEM_CONF"
}

write_conf() {
    # the node as slurmd measures it (CPUs, sockets, cores, threads, RealMemory in MB)
    local node host
    node=$(slurmd -C | head -1) || die "slurmd -C could not measure this machine"
    [[ $node == NodeName=* ]] || die "unexpected slurmd -C output: $node"
    host=${node%% *}
    host=${host#NodeName=}
    cat >"$CONF.tmp" <<EOF
# Written by scripts/local-slurm.sh start; rewritten on each start.
ClusterName=fracpack-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
# a job wider than the node is refused at submission (not left pending for ever)
EnforcePartLimits=ALL
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc=$DIR/log/jobcomp.txt
# finished jobs stay visible to squeue (the profile's status command) for an hour
MinJobAge=3600
ReturnToService=2
SlurmdTimeout=60
$node State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    sed -i '/^UpTime=/d' "$CONF.tmp"
    mv "$CONF.tmp" "$CONF"
}

start_munged() {
    if alive_pid munged >/dev/null; then
        return
    fi
    if [[ ! -s $DIR/munge/munge.key ]]; then
        dd if=/dev/urandom of="$DIR/munge/munge.key.tmp" bs=1024 count=1 status=none
        chmod 600 "$DIR/munge/munge.key.tmp"
        mv "$DIR/munge/munge.key.tmp" "$DIR/munge/munge.key"
    fi
    # --force: munged refuses root and a stale socket otherwise; this one is ours alone
    munged --force --socket="$MUNGE_SOCKET" --key-file="$DIR/munge/munge.key" \
        --pid-file="$DIR/run/munged.pid" --log-file="$DIR/log/munged.log" \
        --seed-file="$DIR/munge/munged.seed" ||
        die "munged did not start: $(tail -3 "$DIR/log/munged.log" 2>/dev/null)"
    munge -n -S "$MUNGE_SOCKET" | unmunge -S "$MUNGE_SOCKET" >/dev/null ||
        die "munged runs but does not encode and decode a credential"
}

start_daemon() {
    local name=$1
    if alive_pid "$name" >/dev/null; then
        return
    fi
    "$name" -f "$CONF" ||
        die "$name did not start: $(tail -5 "$DIR/log/$name.log" 2>/dev/null)"
}

node_state() {
    sinfo --noheader --Node --format=%T 2>/dev/null | head -1
}

wait_idle() {
    local waited=0 state
    while ((waited < START_TIMEOUT)); do
        state=$(node_state)
        case $state in
            idle | mixed | allocated | completing) return 0 ;;
        esac
        sleep 1
        waited=$((waited + 1))
    done
    echo "local-slurm: the node is '${state:-not reported}' after ${START_TIMEOUT}s" >&2
    sinfo --list-reasons >&2 || true
    scontrol show node >&2 || true
    for log in slurmctld slurmd munged; do
        echo "--- $DIR/log/$log.log (tail)" >&2
        tail -8 "$DIR/log/$log.log" >&2 2>/dev/null || true
    done
    die "the Slurm node did not become idle"
}

start() {
    [[ $(id -u) == 0 ]] || die "start needs root (the daemons run as root: SlurmUser=root)"
    mkdir -p "$DIR"/{log,run,state,spool,munge}
    chmod 755 "$DIR/munge"   # the socket must be reachable; the key itself is 0600
    install_packages
    link_system_conf
    if all_running; then
        say "already running"
        wait_idle
        sinfo
        return
    fi
    write_conf
    start_munged
    start_daemon slurmctld
    start_daemon slurmd
    wait_idle
    say "started (state and logs under $DIR)"
    sinfo
}

all_running() {
    local name
    for name in munged slurmctld slurmd; do
        alive_pid "$name" >/dev/null || return 1
    done
}

# ask a daemon to stop (SIGTERM to its pid) and wait until it is gone
stop_daemon() {
    local name=$1 pid waited=0
    pid=$(alive_pid "$name") || return 0
    kill "$pid"
    while alive_pid "$name" >/dev/null; do
        ((waited < 30)) || die "$name (pid $pid) did not stop within 30 s"
        sleep 1
        waited=$((waited + 1))
    done
    say "stopped $name (pid $pid)"
}

stop() {
    stop_daemon slurmd
    stop_daemon slurmctld
    stop_daemon munged
    say "stopped (state and logs kept under $DIR)"
}

status() {
    local name pid rc=0
    for name in munged slurmctld slurmd; do
        if pid=$(alive_pid "$name"); then
            say "$name running (pid $pid)"
        else
            say "$name not running"
            rc=3
        fi
    done
    if ((rc == 0)); then
        sinfo
        case $(node_state) in
            idle | mixed | allocated | completing) ;;
            *) rc=1 ;;
        esac
    fi
    return $rc
}

case ${1:-} in
    start) start ;;
    stop) stop ;;
    status) status ;;
    *)
        echo "usage: $0 start|stop|status" >&2
        exit 2
        ;;
esac
