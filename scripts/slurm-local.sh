#!/usr/bin/env bash
# slurm-local.sh: a throwaway single-node Slurm cluster on localhost.
#
# What it is for: proving that gearsweep's sweeps really run as a Slurm job
# array (each array task runs `gearsweep ... --shard K/N` with
# K=$SLURM_ARRAY_TASK_ID), on a real Slurm (Debian's slurm-wlm), not on a
# mock. The project's CI script .ci/run uses it; so can a person on any Debian
# machine where they are root.
#
# Interface:
#   scripts/slurm-local.sh up
#       Installs Debian's slurm-wlm and munge if missing (apt-get, quiet,
#       non-interactive, no recommends), writes the config, starts munged,
#       slurmctld and slurmd, waits until the node is idle, and prints
#       "slurm: up (node NAME, N CPUs)". Already up: checks and prints the same.
#   scripts/slurm-local.sh down
#       Cancels any jobs, stops the daemons it started (scontrol shutdown, then
#       the pids in its pid files), and removes its state dir. Not up: no-op.
#   scripts/slurm-local.sh run-array N SCRIPT [ARGS...]
#       sbatch --array=0-(N-1) --wait SCRIPT ARGS..., one log per task in the
#       log dir; prints the job id and each task's state and exit code, and
#       exits non-zero if any task failed (or the cluster is not up).
#   scripts/slurm-local.sh env
#       Prints `export SLURM_CONF=...`, for using sbatch/squeue/sinfo by hand:
#       eval "$(scripts/slurm-local.sh env)".
#
# Where things are (the SLURM_LOCAL_* ones can be set in the environment):
#   SLURM_LOCAL_DIR     state dir, default /tmp/slurm-local: the config
#                       ($SLURM_LOCAL_DIR/etc/slurm.conf), the munge key and
#                       socket, slurmctld state, slurmd spool, pid files and
#                       the daemons' logs (log/). `down` removes it.
#   SLURM_CONF          the config file is NOT the default /etc/slurm/slurm.conf:
#                       it is $SLURM_LOCAL_DIR/etc/slurm.conf, and this script
#                       sets SLURM_CONF to it (whatever it was) for every Slurm
#                       command it runs, and so, through sbatch's default
#                       --export=ALL, for the jobs. This script writes nothing
#                       under /etc/slurm or /etc/munge.
#   SLURM_LOCAL_LOGDIR  run-array's per-task logs, default /tmp/slurm-local-logs
#                       (outside the state dir, so they outlive `down`), as
#                       JOBID_TASK.out, stdout and stderr together.
#   SLURM_LOCAL_WAIT    run-array's limit in seconds (default 1800); past it the
#                       job is cancelled and run-array fails.
#
# Caveats:
#   - Root only, Debian/Ubuntu only (apt-get). Meant for a container or a CI
#     machine without systemd: the daemons are started directly, never through
#     systemd or init scripts; during the install a policy-rc.d stops the
#     packages' own services from starting (and is removed again if this
#     script put it there).
#   - Everything runs as root (SlurmUser=root), without cgroups
#     (proctrack/linuxproc, task/none), without accounting (no slurmdbd, so no
#     sacct): task states come from `scontrol show job` (job records stay for
#     MinJobAge, set here to a day) and from the exit code of `sbatch --wait`
#     (the highest exit code over the array's tasks); run-array fails if
#     either shows a failed task.
#   - `sbatch --wait` polls the controller every few seconds: even a trivial
#     array takes about 10 s.
#   - Job ids start again at 1 after `down`, and the per-task logs (JOBID_K.out)
#     of a new run overwrite those of an old one with the same id.
#   - slurmd/slurmctld log errors about mpi/pmix (no PMIx library installed)
#     and munged logs "Unauthorized credential" notes: both are harmless here.
#   - Its own munged on a private socket and key (AuthInfo=socket=...), so a
#     system munge, if any, is neither used nor disturbed.
#   - Ports 6817 (slurmctld) and 6818 (slurmd), reached at 127.0.0.1: another
#     Slurm on the same machine clashes (up then fails and shows the log).
#   - `down` leaves the packages installed (so the next `up` is quick), and the
#     munge key that Debian's munge package makes at install time.
#   - The node's CPUs/memory are what `slurmd -C` sees; memory is not a
#     scheduled resource (CR_CPU), so jobs need no --mem.
set -euo pipefail

DIR="${SLURM_LOCAL_DIR:-/tmp/slurm-local}"
LOGDIR="${SLURM_LOCAL_LOGDIR:-/tmp/slurm-local-logs}"
WAIT_LIMIT="${SLURM_LOCAL_WAIT:-1800}"
CONF="$DIR/etc/slurm.conf"
export SLURM_CONF="$CONF"
MUNGE_SOCKET="$DIR/munge/munge.socket.2"
MARK="$DIR/.slurm-local"
PKGS=(slurm-wlm munge)
# Seconds to wait for each daemon to answer.
START_LIMIT=60

die() { echo "slurm-local: error: $*" >&2; exit 1; }
note() { echo "slurm-local: $*" >&2; }

tail_log() { # name file
    if [[ -s "$2" ]]; then
        echo "---- last lines of $1 ($2) ----" >&2
        tail -n 25 "$2" >&2
        echo "----" >&2
    else
        echo "---- $1: no log at $2 ----" >&2
    fi
}

pid_alive() { # pidfile
    local pid
    [[ -s "$1" ]] || return 1
    pid="$(cat "$1" 2>/dev/null)" || return 1
    [[ "$pid" =~ ^[0-9]+$ ]] && kill -0 "$pid" 2>/dev/null
}

need_root() { [[ "$(id -u)" == 0 ]] || die "must run as root"; }

[[ "$DIR" == /?* && "$DIR" != *' '* ]] || die "SLURM_LOCAL_DIR must be an absolute path without spaces: '$DIR'"

# remove_dir: delete the state dir, but only one this script made.
remove_dir() {
    [[ -e "$DIR" ]] || return 0
    if [[ -e "$MARK" || -z "$(ls -A "$DIR" 2>/dev/null)" ]]; then
        rm -rf "$DIR"
    else
        die "$DIR exists and was not made by this script: not removing it"
    fi
}

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
        command -v sbatch >/dev/null && command -v munged >/dev/null; then
        return
    fi
    command -v apt-get >/dev/null || die "slurm/munge missing and no apt-get to install them"
    note "installing ${PKGS[*]} (apt-get)"
    local made_policy=0
    if [[ ! -e /usr/sbin/policy-rc.d ]]; then
        printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d
        chmod 755 /usr/sbin/policy-rc.d
        made_policy=1
    fi
    local rc=0 log
    log="$(mktemp)"
    {
        apt-get update -qq &&
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
                --no-install-recommends "${PKGS[@]}"
    } >"$log" 2>&1 || rc=$?
    [[ $made_policy == 1 ]] && rm -f /usr/sbin/policy-rc.d
    if [[ $rc != 0 ]]; then
        tail -n 25 "$log" >&2
        rm -f "$log"
        die "apt-get install ${PKGS[*]} failed (exit $rc)"
    fi
    rm -f "$log"
}

write_config() {
    mkdir -p "$DIR"/{etc,munge,state,spool,run,log}
    echo "state dir of scripts/slurm-local.sh; 'down' removes it" >"$MARK"
    # slurmd -C: "NodeName=... CPUs=... RealMemory=..." for this machine.
    local probe
    probe="$(slurmd -C 2>/dev/null | head -n 1)" || true
    [[ "$probe" == NodeName=* ]] || die "slurmd -C gave no NodeName line: '$probe'"
    local node="${probe%% *}"
    node="${node#NodeName=}"
    local rest="${probe#* }"
    cat >"$CONF" <<EOF
# Written by scripts/slurm-local.sh: a single-node cluster on localhost.
ClusterName=gearsweep-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=6817
SlurmdPort=6818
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
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
SlurmctldTimeout=30
SlurmdTimeout=60
MinJobAge=86400
NodeName=$node NodeAddr=127.0.0.1 $rest State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
}

conf_node() { sed -n 's/^NodeName=\([^ ]*\) .*/\1/p' "$CONF"; }

# spawn NAME CMD...: start a daemon in the foreground mode of its own (-D/-F),
# detached (setsid, no stdin, output to log/NAME.out); sets SPAWNED to its pid.
SPAWNED=""
spawn() {
    local name="$1"
    shift
    setsid "$@" </dev/null >>"$DIR/log/$name.out" 2>&1 &
    SPAWNED=$!
    echo "$SPAWNED" >"$DIR/run/$name.pid"
}

# fail_start NAME WHY: print the daemon's logs, stop what this run started
# (the state dir and its logs stay for a look), and exit non-zero.
fail_start() {
    local name="$1" why="$2" f
    for f in "$DIR/log/$name.out" "$DIR/log/$name.log"; do
        tail_log "$(basename "$f")" "$f"
    done
    stop_all
    die "$name: $why (logs in $DIR/log; '$0 down' removes them)"
}

# ping_ok: the controller answers (bounded: a wrong listener on the port would
# otherwise hold scontrol for its MessageTimeout).
ping_ok() { timeout 5 scontrol ping 2>/dev/null | grep -q 'is UP'; }

start_munged() {
    pid_alive "$DIR/run/munged.pid" && return
    local key="$DIR/munge/munge.key"
    if [[ ! -s "$key" ]]; then
        mungekey --create --keyfile="$key" --force >/dev/null 2>&1 ||
            dd if=/dev/urandom of="$key" bs=1024 count=1 status=none
    fi
    chown root:root "$key"
    chmod 400 "$key"
    rm -f "$MUNGE_SOCKET" "$MUNGE_SOCKET.lock"
    # --force: the state dir may sit under a world-writable /tmp, which munged
    # otherwise refuses.
    spawn munged munged --foreground --force \
        --key-file="$key" \
        --socket="$MUNGE_SOCKET" \
        --pid-file="$DIR/run/munged.pid" \
        --log-file="$DIR/log/munged.log" \
        --seed-file="$DIR/munge/munged.seed"
    local pid=$SPAWNED end=$((SECONDS + START_LIMIT))
    while ((SECONDS < end)); do
        if munge -n --socket="$MUNGE_SOCKET" 2>/dev/null |
            unmunge --socket="$MUNGE_SOCKET" >/dev/null 2>&1; then
            return
        fi
        kill -0 "$pid" 2>/dev/null || fail_start munged "exited during start"
        sleep 0.2
    done
    fail_start munged "no answer on $MUNGE_SOCKET in ${START_LIMIT}s"
}

start_slurmctld() {
    if ! pid_alive "$DIR/run/slurmctld.pid"; then
        # -D: stay in the foreground (spawn detaches it); -i: ignore errors
        # reading old state.
        spawn slurmctld slurmctld -D -i -f "$CONF"
        local pid=$SPAWNED end=$((SECONDS + START_LIMIT))
        while ((SECONDS < end)); do
            ping_ok && return
            kill -0 "$pid" 2>/dev/null || fail_start slurmctld "exited during start"
            sleep 0.2
        done
        fail_start slurmctld "no answer to 'scontrol ping' in ${START_LIMIT}s"
    fi
    ping_ok || fail_start slurmctld "runs (pid $(cat "$DIR/run/slurmctld.pid")) but does not answer 'scontrol ping'"
}

start_slurmd() {
    local node="$1" pid=""
    if ! pid_alive "$DIR/run/slurmd.pid"; then
        spawn slurmd slurmd -D -f "$CONF" -N "$node"
        pid=$SPAWNED
    fi
    local state="" end=$((SECONDS + START_LIMIT))
    while ((SECONDS < end)); do
        state="$(timeout 5 sinfo -h -n "$node" -o '%t' 2>/dev/null | head -n 1)" || true
        case "$state" in
            idle | mix | alloc | comp) return ;;
            # A node drained/down from an earlier run: ReturnToService=2 brings
            # it back on registration, but an explicit resume does no harm.
            drain* | drng | down*) scontrol update NodeName="$node" State=RESUME >/dev/null 2>&1 || true ;;
        esac
        if [[ -n "$pid" ]] && ! kill -0 "$pid" 2>/dev/null; then
            fail_start slurmd "exited during start"
        fi
        sleep 0.2
    done
    timeout 5 scontrol show node "$node" >&2 2>/dev/null || true
    tail_log slurmctld.log "$DIR/log/slurmctld.log"
    fail_start slurmd "node $node not idle after ${START_LIMIT}s (last state: '${state:-none}')"
}

cmd_up() {
    need_root
    install_packages
    if ! pid_alive "$DIR/run/munged.pid" && ! pid_alive "$DIR/run/slurmctld.pid" &&
        ! pid_alive "$DIR/run/slurmd.pid"; then
        # Nothing of ours runs: start from a clean state dir.
        remove_dir
        write_config
    elif [[ ! -s "$CONF" ]]; then
        die "daemons from $DIR run but $CONF is gone: run '$0 down' first"
    fi
    local node
    node="$(conf_node)"
    start_munged
    start_slurmctld
    start_slurmd "$node"
    local cpus
    cpus="$(sinfo -h -n "$node" -o '%c' | head -n 1)"
    echo "slurm: up (node $node, $cpus CPUs)"
}

stop_pid() { # name pidfile
    local pid i
    [[ -s "$2" ]] || return 0
    pid="$(cat "$2" 2>/dev/null)" || return 0
    [[ "$pid" =~ ^[0-9]+$ ]] || return 0
    for ((i = 0; i < 50; i++)); do
        kill -0 "$pid" 2>/dev/null || return 0
        [[ $i == 0 ]] && kill -TERM "$pid" 2>/dev/null
        sleep 0.2
    done
    note "$1 (pid $pid) ignored SIGTERM; sending SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
}

# stop_all: cancel jobs, `scontrol shutdown` (stops slurmctld and slurmd),
# then SIGTERM (SIGKILL after 10 s) whatever of ours still runs.
stop_all() {
    if [[ -s "$CONF" ]] && pid_alive "$DIR/run/slurmctld.pid" && ping_ok; then
        timeout 10 scancel --full --quiet --user=root >/dev/null 2>&1 || true
        timeout 10 scontrol shutdown >/dev/null 2>&1 || true
    fi
    stop_pid slurmd "$DIR/run/slurmd.pid"
    stop_pid slurmctld "$DIR/run/slurmctld.pid"
    stop_pid munged "$DIR/run/munged.pid"
}

cmd_down() {
    need_root
    if [[ ! -d "$DIR" ]]; then
        echo "slurm: down (was not up)"
        return
    fi
    stop_all
    remove_dir
    echo "slurm: down"
}

cmd_run_array() {
    [[ $# -ge 2 ]] || die "usage: $0 run-array N SCRIPT [ARGS...]"
    local n="$1" script="$2"
    shift 2
    [[ "$n" =~ ^[1-9][0-9]*$ ]] || die "N must be a positive integer, got '$n'"
    [[ -f "$script" ]] || die "no such batch script: $script"
    if [[ ! -s "$CONF" ]] || ! ping_ok; then
        die "cluster is not up: run '$0 up' first"
    fi
    mkdir -p "$LOGDIR"
    local out rc=0
    out="$(mktemp)"
    # --wait: exit code = highest exit code over the array's tasks.
    timeout --foreground "$WAIT_LIMIT" \
        sbatch --parsable --wait --array="0-$((n - 1))" \
        --output="$LOGDIR/%A_%a.out" --job-name="$(basename "$script")" \
        "$script" "$@" >"$out" 2>&1 &
    local sb=$! jobid="" i
    # Interrupted: cancel the job rather than leave it running.
    trap 'kill "$sb" 2>/dev/null; [[ -n "$jobid" ]] && scancel "$jobid" 2>/dev/null; exit 130' INT TERM
    # Report the job id as soon as sbatch prints it.
    for ((i = 0; i < 300; i++)); do
        jobid="$(grep -m1 -oE '^[0-9]+' "$out" || true)"
        [[ -n "$jobid" ]] && break
        kill -0 "$sb" 2>/dev/null || break
        sleep 0.1
    done
    [[ -n "$jobid" ]] && echo "slurm: job $jobid (array 0-$((n - 1)), logs $LOGDIR/${jobid}_K.out)"
    wait "$sb" || rc=$?
    trap - INT TERM
    grep -vE '^[0-9]+$' "$out" >&2 || true
    rm -f "$out"
    if [[ -z "$jobid" ]]; then
        die "sbatch did not submit (exit $rc)"
    fi
    if [[ $rc == 124 ]]; then
        scancel "$jobid" >/dev/null 2>&1 || true
        note "job $jobid still running after ${WAIT_LIMIT}s: cancelled"
    fi
    # Per-task states from the controller's job records (no accounting here).
    local failed=0 seen=0 line task state code
    while read -r line; do
        [[ -n "$line" ]] || continue
        task="$(sed -n 's/.* ArrayTaskId=\([^ ]*\).*/\1/p' <<<"$line")"
        state="$(sed -n 's/.* JobState=\([^ ]*\).*/\1/p' <<<"$line")"
        code="$(sed -n 's/.* ExitCode=\([^ ]*\).*/\1/p' <<<"$line")"
        seen=$((seen + 1))
        echo "slurm: task $task: $state exit $code (log $LOGDIR/${jobid}_$task.out)"
        [[ "$state" == COMPLETED && "$code" == 0:0 ]] || failed=$((failed + 1))
    done < <(scontrol -o show job "$jobid" 2>/dev/null |
        sed -n 's/.* ArrayTaskId=\([0-9][0-9]*\) .*/\1 &/p' | sort -n | cut -d' ' -f2-)
    if [[ $seen != "$n" ]]; then
        # Records go MinJobAge after a task ends; sbatch's exit code still counts.
        note "$seen of $n task records left for job $jobid (scontrol show job); judging the rest by sbatch's exit code"
    fi
    if [[ $rc != 0 || $failed != 0 ]]; then
        echo "slurm: job $jobid FAILED (sbatch --wait exit $rc, $failed task(s) not COMPLETED 0:0)"
        return 1
    fi
    echo "slurm: job $jobid: all $n tasks COMPLETED"
}

case "${1:-}" in
    up) cmd_up ;;
    down) cmd_down ;;
    run-array) shift; cmd_run_array "$@" ;;
    env) echo "export SLURM_CONF=$CONF" ;;
    *)
        sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0" >&2
        exit 2
        ;;
esac
