#!/usr/bin/env bash
# record-set.sh BIN DIR: the small sweeps whose /sweep/* and /map/* records a
# refactoring must leave byte-identical, written into DIR by the binary BIN
# (a Fig. 4-like sweep on the CPU with its plots and on the GPU with a check,
# a 2D map, an --initial ensemble, a continuation, simulate, paper --fig 5,
# four shards and their merge). Compare two sets with scripts/record-hash.py:
#   scripts/record-set.sh OLD_BIN old; scripts/record-set.sh NEW_BIN new
#   for f in old/*.mcap; do diff <(scripts/record-hash.py $f | tail -n +2) \
#     <(scripts/record-hash.py new/$(basename $f) | tail -n +2); done
set -u
BIN=$1; D=$2; mkdir -p "$D"
export WGPU_BACKEND=vulkan XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp/xdg}; mkdir -p $XDG_RUNTIME_DIR; chmod 700 $XDG_RUNTIME_DIR
C="--cycles 20 --transient 50"
$BIN sweep --model all --speed 2000:3200:100 $C --lyapunov --spectrum --backend cpu --out $D/fig4cpu.mcap --plot $D/fig4cpu > $D/fig4cpu.txt 2>&1
$BIN sweep --model all --speed 2000:3200:200 $C --lyapunov --spectrum --backend gpu --check 3 --out $D/fig4gpu.mcap > $D/fig4gpu.txt 2>&1
$BIN sweep --model improved --speed 2000:3000:250 --ra 0.4:1.2:0.4 $C --lyapunov --backend cpu --out $D/map.mcap > $D/map.txt 2>&1
$BIN sweep --speed 2000 --cycles 10 --transient 10 --backend cpu --initial 64 --out $D/init.mcap > $D/init.txt 2>&1
$BIN sweep --speed 2000:2400:100 --continuation both --cycles 10 --transient 20 --backend cpu --out $D/cont.mcap > $D/cont.txt 2>&1
$BIN simulate --speed 3000 --cycles 20 --transient 50 --out $D/sim.mcap > $D/sim.txt 2>&1
$BIN paper --fig 5 --out $D/paper5 --backend cpu > $D/paper5.txt 2>&1
for i in 0 1 2 3; do $BIN sweep --speed 2000 --cycles 10 --transient 10 --backend cpu --initial 64 --shard $i/4 --out $D/shard$i.mcap > /dev/null 2>&1; done
$BIN merge $D/merged.mcap $D/shard0.mcap $D/shard1.mcap $D/shard2.mcap $D/shard3.mcap > $D/merge.txt 2>&1
echo done
