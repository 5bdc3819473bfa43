for r in 1 2 3; do for v in A B C; do P=/tmp/wt$v
KF_ROOT=$P PYTHONPATH=$P NUMBA_NUM_THREADS=1 /work/venv/bin/python bits.py coarse 1500 2>&1 | head -1 | sed "s/^/$v /"
KF_ROOT=$P PYTHONPATH=$P NUMBA_NUM_THREADS=1 /work/venv/bin/python profpeer_t.py $P xcoarse 800 2>&1 | tail -1 | sed "s/^/$v /"
done; done
