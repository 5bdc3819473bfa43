# Trees alternated, four rounds, one thread, nothing else running: A = /tmp/wtA (0.7.5, 60f9537),
# B = /tmp/wtB (0.7.6); worktrees made with `git worktree add -f /tmp/wtA 60f9537` (the shipped meshes are in each).
# States: coarse2500.npz = `KF_ROOT=TREE PYTHONPATH=TREE python ../v074/bits.py coarse 2500 save:coarse2500.npz`
# (2503 steps from free fall: the pile is forming); default.npz = the final state of a default run
# (`kinetic-flow run --out DIR`, DIR/result.npz). Run from this folder: bash ab.sh > ab.txt
for r in 1 2 3 4; do for v in A B; do P=/tmp/wt$v
PYTHONPATH=$P NUMBA_NUM_THREADS=1 /work/venv/bin/python steady_steps.py $P coarse coarse2500.npz 400 2>&1 | tail -1 | sed "s/^/$v /"
PYTHONPATH=$P NUMBA_NUM_THREADS=1 /work/venv/bin/python steady_steps.py $P default default.npz 120 2>&1 | tail -1 | sed "s/^/$v /"
PYTHONPATH=$P NUMBA_NUM_THREADS=1 /work/venv/bin/python ../v074/stage_1e4.py $P 2>&1 | tail -1 | sed "s/^/$v stage 1e4: /"
done; done
