#!/bin/bash
# A throwaway one-node SLURM cluster on this machine, for testing studies/slurm/sweep.sbatch.
#
#     studies/slurm/local_cluster.sh run -- COMMAND [ARG...]
#
# starts munged, slurmctld and slurmd with their own key, socket, config, state, spool, log
# and PID files in a fresh temporary directory (nothing under /etc, /run or /var is read or
# written, so a system munged or SLURM is left alone), waits (at most 60 s) until `sinfo`
# shows the node idle, then runs COMMAND with SLURM_CONF exported (the generated slurm.conf
# names munge's socket in AuthInfo, so sbatch, squeue, scancel, sinfo, scontrol need nothing
# else) and LOCAL_CLUSTER_DIR set to the temporary directory. When COMMAND ends, or this
# script fails or is signalled, a trap on EXIT cancels every job left, stops slurmd,
# slurmctld and munged, and removes the directory (LOCAL_CLUSTER_KEEP=1 keeps it). The exit
# status is COMMAND's.
#
# The cluster: one node, this host (`hostname -s`, at 127.0.0.1) with the CPUs and memory
# `slurmd -C` reports; one default partition `local`; select/cons_tres (CR_Core),
# proctrack/linuxproc, task/none (no cgroups needed), no accounting (no slurmdbd, so no
# sacct); SlurmUser root; free ports from 6817/6818 upward. MinJobAge is short so that
# `sbatch --wait` polls every 2 s instead of backing off to 32 s.
#
# Needs root (slurmd runs jobs as their submitter). When slurmctld, slurmd, munged or sbatch
# is missing it installs them as root with `apt-get install -y slurm-wlm munge`; when it
# cannot (not root, or no apt-get) it exits 77 with the reason on stderr. Startup failures
# exit 1 with the daemons' log tails on stderr.
set -euo pipefail

readonly UNAVAILABLE=77

die() {
    echo "local_cluster.sh: $*" >&2
    exit 1
}

usage() {
    echo "usage: $0 run -- COMMAND [ARG...]" >&2
    exit 2
}

[[ $# -ge 3 && $1 == run && $2 == -- ]] || usage
shift 2

have_slurm() {
    local tool
    for tool in slurmctld slurmd munged sbatch sinfo squeue scancel; do
        command -v "$tool" >/dev/null 2>&1 || [[ -x /usr/sbin/$tool ]] || return 1
    done
}

export PATH="$PATH:/usr/sbin:/sbin"
if ! have_slurm; then
    if [[ $(id -u) -ne 0 ]]; then
        echo "local_cluster.sh: SLURM (slurmctld, slurmd, sbatch) or munge is not installed" \
            "and this is not root, so it cannot be installed (apt-get install slurm-wlm" \
            "munge) and slurmd could not run jobs anyway" >&2
        exit "$UNAVAILABLE"
    fi
    if ! command -v apt-get >/dev/null 2>&1; then
        echo "local_cluster.sh: SLURM or munge is not installed and there is no apt-get" \
            "to install it with" >&2
        exit "$UNAVAILABLE"
    fi
    echo "local_cluster.sh: SLURM or munge is missing; installing them:" \
        "apt-get install -y slurm-wlm munge" >&2
    # The packages' own services must not start: this script runs its own daemons.
    policy_rc=/usr/sbin/policy-rc.d
    made_policy=
    if [[ ! -e $policy_rc ]]; then
        printf '#!/bin/sh\nexit 101\n' >"$policy_rc" && chmod +x "$policy_rc" && made_policy=1
    fi
    installed=0
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        slurm-wlm munge; } >&2 || installed=$?
    [[ -n $made_policy ]] && rm -f "$policy_rc"
    if [[ $installed -ne 0 ]] || ! have_slurm; then
        echo "local_cluster.sh: apt-get install slurm-wlm munge failed" >&2
        exit "$UNAVAILABLE"
    fi
fi
if [[ $(id -u) -ne 0 ]]; then
    echo "local_cluster.sh: SLURM is installed, but a one-node cluster needs root (slurmd" \
        "runs jobs as their submitter, SlurmUser=root)" >&2
    exit "$UNAVAILABLE"
fi

dir=$(mktemp -d "${TMPDIR:-/tmp}/legible-slurm.XXXXXX")
chmod 700 "$dir"
export LOCAL_CLUSTER_DIR="$dir"
munged_pid= slurmctld_pid= slurmd_pid= command_pid=

# Waits at most $2 tenths of a second for process $1 to end.
wait_gone() {
    local pid=$1 tenths=$2
    while kill -0 "$pid" 2>/dev/null && ((tenths-- > 0)); do
        sleep 0.1
    done
    ! kill -0 "$pid" 2>/dev/null
}

stop() {
    local pid=$1
    [[ -n $pid ]] || return 0
    kill -TERM "$pid" 2>/dev/null || return 0
    wait_gone "$pid" 100 || kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
}

cleanup() {
    local status=$?
    trap - EXIT INT TERM HUP
    set +e
    stop "$command_pid"
    if [[ -n $slurmctld_pid && -n $slurmd_pid ]] && kill -0 "$slurmctld_pid" 2>/dev/null; then
        # Jobs' slurmstepd processes outlive slurmd: cancel them, then wait for the queue
        # to drain (at most 15 s).
        if [[ -n $(squeue -h -o %i 2>/dev/null) ]]; then
            scancel --full --quiet --signal=KILL "--user=$(id -un)" 2>/dev/null
            scancel --quiet "--user=$(id -un)" 2>/dev/null
            local tenths=150
            while [[ -n $(squeue -h -t running,completing -o %i 2>/dev/null) ]] &&
                ((tenths-- > 0)); do
                sleep 0.1
            done
        fi
    fi
    stop "$slurmd_pid"
    stop "$slurmctld_pid"
    stop "$munged_pid"
    if [[ ${LOCAL_CLUSTER_KEEP:-} == 1 ]]; then
        echo "local_cluster.sh: kept $dir" >&2
    else
        rm -rf "$dir"
    fi
    exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'exit 129' HUP

logs() {
    local log
    for log in "$dir"/log/*; do
        [[ -s $log ]] || continue
        echo "--- $log (last 30 lines)" >&2
        tail -n 30 "$log" >&2
    done
}

# A TCP port from $1 upward that nothing listens on.
free_port() {
    local port=$1
    while ss -Hltn "sport = :$port" 2>/dev/null | grep -q .; do
        ((port++))
    done
    echo "$port"
}

# munge: a key of its own, and its own socket, PID, seed and log files.
mkdir -p "$dir"/munge "$dir"/log "$dir"/state "$dir"/spool
chmod 700 "$dir"/munge
if command -v mungekey >/dev/null 2>&1 || [[ -x /usr/sbin/mungekey ]]; then
    mungekey --create --keyfile="$dir/munge/munge.key" --force >/dev/null
else
    dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
fi
chmod 400 "$dir/munge/munge.key"
socket=$dir/munge/munge.socket
munged --foreground --force --socket="$socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munge/munged.pid" --seed-file="$dir/munge/munged.seed" \
    --log-file="$dir/log/munged.log" >>"$dir/log/munged.out" 2>&1 &
munged_pid=$!
tenths=100
until [[ -S $socket ]]; do
    kill -0 "$munged_pid" 2>/dev/null || { logs; die "munged exited at start"; }
    ((tenths-- > 0)) || { logs; die "munged did not create its socket in 10 s"; }
    sleep 0.1
done

# slurm.conf: this host as the only node, with what slurmd measures of it.
host=$(hostname -s 2>/dev/null || hostname)
node=$(slurmd -C 2>/dev/null | grep -m1 '^NodeName=' || true)
if [[ -n $node ]]; then
    # Drop NodeName and the UpTime slurmd -C appends; keep CPUs, sockets, cores, memory.
    resources=$(sed -e 's/^NodeName=[^ ]* *//' -e 's/ *UpTime=.*$//' <<<"$node")
else
    resources="CPUs=$(nproc) RealMemory=$(($(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024))"
fi
ctld_port=$(free_port 6817)
slurmd_port=$(free_port $((ctld_port + 1)))
export SLURM_CONF="$dir/slurm.conf"
cat >"$SLURM_CONF" <<EOF
# Generated by studies/slurm/local_cluster.sh: a one-node cluster in $dir.
ClusterName=legible-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/plugstack.conf
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
ReturnToService=2
MinJobAge=4
KillWait=5
SlurmdTimeout=60
InactiveLimit=0
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host $resources State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
: >"$dir/plugstack.conf"

slurmctld -D -f "$SLURM_CONF" >>"$dir/log/slurmctld.out" 2>&1 &
slurmctld_pid=$!
slurmd -D -f "$SLURM_CONF" -N "$host" >>"$dir/log/slurmd.out" 2>&1 &
slurmd_pid=$!

tenths=600
until [[ $(sinfo -h -n "$host" -o %T 2>/dev/null) == idle ]]; do
    kill -0 "$slurmctld_pid" 2>/dev/null || { logs; die "slurmctld exited at start"; }
    kill -0 "$slurmd_pid" 2>/dev/null || { logs; die "slurmd exited at start"; }
    if ((tenths-- <= 0)); then
        sinfo -N -l >&2 || true
        logs
        die "the node $host was not idle within 60 s"
    fi
    sleep 0.1
done

# COMMAND runs in the background (with this script's stdin) so that a signal reaches the
# traps at once.
status=0
"$@" <&0 &
command_pid=$!
wait "$command_pid" || status=$?
command_pid=
exit "$status"
