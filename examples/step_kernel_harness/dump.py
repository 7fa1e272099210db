# Writes the positive scheme's A (CSR: .indptr int32, .indices int32, .data float64) and b of case R
# (compact supports, h = dx) on the lattice and the jittered cube at dx = 0.05 and 0.025, for the C++
# harness next to it (kernels.cpp, drive.cpp; docs/performance.md, "The step at its hardware limit").
# Run from an empty directory: python examples/step_kernel_harness/dump.py
import sys, numpy as np, sphheat_core as sh
sys.path.insert(0, __import__('os').path.join(__import__('os').path.dirname(__file__), '..'))
import step_kernel_benchmark as skb
BOX = dict(lower=(-1.0,-1.0,-1.0), upper=(1.0,1.0,1.0))
for dx in (0.05, 0.025):
    for body in ("lattice", "jittered"):
        if body == "jittered":
            s = skb.jittered_solver(sh, dx, 2, dict(support="compact"))
        else:
            s = sh.Solver.box(**BOX, dx=dx, h_over_dx=1.0, threads=2, support="compact")
        s.set_convection("all", alpha=1.0, ambient=0.0)
        a, b = s.semi_discrete_operator()
        dt = s.gershgorin_dt()
        tag = f"{body}_{dx}"
        a.indptr.astype(np.int32).tofile(tag + ".indptr")
        a.indices.astype(np.int32).tofile(tag + ".indices")
        a.data.astype(np.float64).tofile(tag + ".data")
        b.astype(np.float64).tofile(tag + ".b")
        print(tag, a.shape[0], a.nnz, a.nnz / a.shape[0], dt, a.data.nbytes/1e6, flush=True)
