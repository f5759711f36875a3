#!/bin/bash
# interleaved old / new `fsi bench sph` (flowing 3D dam break, 57 144 particles, 150 steps),
# old = the revision before the fixed-order pair loop, unpacked with
#   mkdir /tmp/thr_old && git archive ca20f6b | tar -x -C /tmp/thr_old
# new = the worktree; each run is a fresh interpreter with PYTHONPATH set to one of them
PY=/work/wt/threads/.venv/bin/python
cd /tmp/thr
B='import sys; from fsi.studies.sph_bench import main; sys.exit(main(sys.argv[1:]))'
ARGS="--particles 2e4 --steps 150 --dims 3 --rest-particles 1e4 --rest-steps 3"
# warm the caches (the old one was warm from an earlier round, hence the no-op)
:  --dims 3 --rest-particles 2e3 --rest-steps 1 --threads 1 --out /tmp/thr/warm_old > /tmp/thr/warm_old.log 2>&1
PYTHONPATH=/work/wt/threads $PY -c "$B" --particles 2e4 --steps 3 --dims 3 --rest-particles 2e3 --rest-steps 1 --threads 1 --out /tmp/thr/warm_new > /tmp/thr/warm_new.log 2>&1
for rep in 1 2; do
  for T in 1 2; do
    for v in old new; do
      if [ $v = old ]; then P=/tmp/thr_old; else P=/work/wt/threads; fi
      echo "=== $v T=$T rep=$rep $(uptime)"
      PYTHONPATH=$P $PY -c "$B" $ARGS --threads $T --out /tmp/thr/b_${v}_${T}_${rep} 2>&1 | grep -v Warning | grep -v _lib_handle
    done
  done
done
echo "=== done $(uptime)"
