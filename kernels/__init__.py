"""Warp kernels and functions: the mathematics of warpsph (installed as ``warpsph.kernels``)."""
