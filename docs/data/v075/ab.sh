# Trees alternated, three rounds, nothing else running: A = 1c394ef (0.7.4), B = 33802cd (0.7.5),
# worktrees in /tmp/wtA, /tmp/wtB (git worktree add -f /tmp/wtA 1c394ef; the shipped meshes are in each).
# Run from this folder: bash ab.sh > ab.txt
V74=../v074
for r in 1 2 3; do for v in A B; do P=/tmp/wt$v
KF_ROOT=$P PYTHONPATH=$P NUMBA_NUM_THREADS=1 /work/venv/bin/python $V74/bits.py coarse 1500 2>&1 | head -1 | sed "s/^/$v /"
KF_ROOT=$P PYTHONPATH=$P NUMBA_NUM_THREADS=1 /work/venv/bin/python $V74/profpeer_t.py $P xcoarse 800 2>&1 | tail -1 | sed "s/^/$v /"
(cd $P && PYTHONPATH=$P NUMBA_NUM_THREADS=1 /work/venv/bin/python benchmarks/run.py throughput --sizes 1e4 --no-numpy --json 2>/dev/null) \
  | /work/venv/bin/python -c "import json,sys; r=json.load(sys.stdin)['rows'][0]; print('$v throughput 1e4: stage %.3f us/node, step %.2f us/node, spmv ratio %.1f' % (r['hyperbolic_us_per_node_stage'], r['step_us_per_node'], r['spmv_ratio']))"
done; done
