"""Compiled (numba) kernels of the allocators, one module per solver plus their shared core.

=====================  =================================================================
``core``               status codes, tolerances, dense solves, the row check ``finish_row``
``layout``             the output row layout of every kernel (offsets, defined once)
``barrier``            entry points of the paper's barrier method (Section IV-B) ...
``barrier_method``     ... its Phase I / Phase II loop,
``barrier_terms``      ... the barrier objective terms and derivatives,
``barrier_kkt``        ... and its active-set / polish KKT solves
``dual``               entry points of the dual semismooth Newton method ...
``dual_newton``        ... the sector projection and the Newton loop
``closed_form``        the S2Q closed form (Section V-C)
=====================  =================================================================

The Python wrappers (:mod:`smqtool.allocation.barrier`, ``.dual``, ``.closed_form``)
pack the platform data, call these and build result objects.
"""
