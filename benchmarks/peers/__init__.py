"""Contenders for benchmarks/bench_peers.py: the same model, grid, method and
windows as the Taichi kernel, written the way a user of another tool would.

Every module here exposes

    NAME                 a short label for the table
    available() -> str   "" when it can run, otherwise why not
    compile(problem)     JIT compile (if any) on a tiny problem; seconds
    run(problem) -> Out  integrate ``problem`` (transient + recorded window)

and :mod:`.common` holds the problem definition, the forcing table and the
observer conventions they share with the Taichi kernel
(bevel_taichi/kernels/sweep.py).
"""
