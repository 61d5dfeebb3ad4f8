#!/usr/bin/env bash
# The Slurm job array of reports/README.md ("More than one machine"), run
# for real on a one-node Slurm cluster this test starts and stops itself
# (Debian's slurmctld, slurmd and munge, from scripts/setup.sh; as root):
# the README's script, with 3 tasks instead of 8, sweeps 3 shards that
# merge into the plan's rows, every metric identical to one run's.
set -uo pipefail
bin=$1 root=$2
. "$(dirname "$0")/lib.sh"
export SSAOVAL_PROGRESS=0
for p in slurmctld slurmd sbatch sinfo munged; do
  command -v "$p" > /dev/null || { skip "$p is missing (Slurm and munge)"; finish; exit; }
done
[ "$(id -u)" = 0 ] || { bad "the test cluster is started as root (CI runs as root)"; finish; exit; }

# ---- a one-node cluster of our own: its own ports, state and munge socket ----
host=$(hostname -s)
cl=$tmp/cluster
mkdir -p "$cl/state" "$cl/spool" "$cl/munge"
chmod 700 "$cl/munge"
dd if=/dev/urandom of="$cl/munge/munge.key" bs=1024 count=1 2> /dev/null
chmod 400 "$cl/munge/munge.key"
port=$((20000 + $$ % 20000))
cat > "$cl/slurm.conf" <<CONF
ClusterName=ssaoval-test
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$cl/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$cl/state
SlurmdSpoolDir=$cl/spool
SlurmctldPidFile=$cl/slurmctld.pid
SlurmdPidFile=$cl/slurmd.pid
SlurmctldLogFile=$cl/slurmctld.log
SlurmdLogFile=$cl/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$cl/slurm.conf
pids=()
stop_cluster() { for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done; wait 2> /dev/null; }
trap 'stop_cluster; rm -rf "$tmp"' EXIT
munged --force --key-file "$cl/munge/munge.key" --socket "$cl/munge/munge.socket" \
  --pid-file "$cl/munge/munged.pid" --seed-file "$cl/munge/seed" --log-file "$cl/munge/munged.log" -F \
  > "$cl/munge/out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$cl/munge/munge.socket" ] && break; sleep 0.1; done
slurmctld -D -i > "$cl/ctld.out" 2>&1 & pids+=($!)
slurmd -D > "$cl/d.out" 2>&1 & pids+=($!)
up=0
for _ in $(seq 100); do
  sinfo -h -o '%T' 2> /dev/null | grep -q idle && { up=1; break; }
  sleep 0.2
done
[ "$up" = 1 ] && ok || { bad "the cluster did not come up: $(tail -3 "$cl/slurmctld.log" "$cl/slurmd.log" 2>&1)"; finish; exit; }

# ---- the README's job array, 3 tasks --------------------------------------
cat > "$tmp/sweep.json" <<JSON
{"size": [48, 27],
 "scenes": [{"file": "$root/scenes/bundled/corner.gltf"}, {"file": "$root/scenes/bundled/room.gltf"}],
 "ssao": {"kernel": [8, 20], "noise": [4, "off"], "blur": [4, "off"], "grid": ["kernel", "noise", "blur"],
          "repeat": 1, "seed": [1, 2, 3, 4]},
 "reference": {"stderr": 0.05, "max_spp": 64}, "converged": {"kernel": 64}}
JSON
# The script as the README prints it (the first sh block after "A Slurm job
# array"), its 8 tasks made 3.
python3 - "$root/reports/README.md" "$tmp/job.sh" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
block = re.search(r"A Slurm job array[^\n]*\n+```sh\n(.*?)```", text, re.S).group(1)
assert "--array=1-8" in block and "/8" in block, block
open(sys.argv[2], "w").write(block.replace("--array=1-8", "--array=1-3").replace("/8 ", "/3 "))
PY
mkdir -p "$tmp/work"
(cd "$tmp/work" && cp "$tmp/sweep.json" sweep.json && \
  PATH="$(dirname "$bin"):$PATH" sbatch --wait --cpus-per-task=1 -o "$tmp/work/task-%a.out" "$tmp/job.sh" > "$tmp/sbatch.out" 2>&1) \
  && ok || bad "sbatch --wait: $(cat "$tmp/sbatch.out" "$tmp"/work/task-*.out 2>/dev/null | tail -5)"
[ "$(ls -d "$tmp"/work/shards/* 2>/dev/null | wc -l)" = 3 ] && ok || bad "3 shards expected: $(ls "$tmp/work/shards" 2>&1)"
(cd "$tmp/work" && "$bin" sweep --merge shards/* -o results > "$tmp/merge.out" 2>&1 && "$bin" report results > /dev/null 2>&1) \
  && ! grep -q missing "$tmp/merge.out" && ok || bad "merge of the array's shards: $(cat "$tmp/merge.out")"

# ---- the same rows as one run ----------------------------------------------
"$bin" sweep "$tmp/sweep.json" -o "$tmp/one" > /dev/null 2>&1 && ok || bad "the single run"
python3 - "$tmp/one/results.json" "$tmp/work/results/results.json" <<'PY' && ok || bad "the array's rows differ from one run's"
import json, sys
def rows(p):
    return {(r["scene"], r["id"]): (r["metrics"], r["error_split"]) for r in json.load(open(p))["rows"]}
a, b = rows(sys.argv[1]), rows(sys.argv[2])
planned = json.load(open(sys.argv[2]))["points_planned"]
assert len(a) == planned and a.keys() == b.keys(), (len(a), len(b), planned)
assert a == b, [k for k in a if a[k] != b[k]][:3]
PY
finish
