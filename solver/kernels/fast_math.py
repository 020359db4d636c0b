"""Floating-point flags of the hot kernels.

Contraction (FMA) and reassociation let LLVM vectorise the 6D loops; NaN/inf assumptions are *not*
made, because the kernels must keep IEEE semantics for the input checks done around them.
"""

FAST_MATH = {"contract", "reassoc", "arcp"}
