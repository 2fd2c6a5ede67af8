"""The divisions, square roots, and the shape functions' cos and exp of the neighbour loops: on a
GPU the hardware's approximations (a few ulp; two instructions instead of the 10 to 20 of the
correctly rounded ones, which the force pass, bound by instruction issue, pays per pair), on the
CPU the correctly rounded ones. The physics is the same on both: a float32 rounding's difference
in a pair term."""

import warp as wp


@wp.func_native("""
#if defined(__CUDA_ARCH__)
float q;
asm("div.approx.ftz.f32 %0, %1, %2;" : "=f"(q) : "f"(a), "f"(b));
return q;
#else
return a / b;
#endif
""")
def divide(a: float, b: float) -> float:
    """a / b (on a GPU: 2 ulp for 1.2e-38 < |b| < 8e37; a quotient below 1.2e-38 is 0)."""
    ...


@wp.func_native("""
#if defined(__CUDA_ARCH__)
float r;
asm("sqrt.approx.ftz.f32 %0, %1;" : "=f"(r) : "f"(x));
return r;
#else
return sqrtf(x);
#endif
""")
def root(x: float) -> float:
    """sqrt(x) for x >= 0 (on a GPU: the hardware's approximation, exact at 0, 0 below 1e-38)."""
    ...


@wp.func_native("""
#if defined(__CUDA_ARCH__)
return __cosf(x);
#else
return cosf(x);
#endif
""")
def cosine(x: float) -> float:
    """cos(x) for the bounded arguments of a pair's shape function, |x| < 2 pi (on a GPU: the
    hardware's, absolute error 4e-7 within pi and below 2e-6 to 3 pi / 2; the correctly rounded
    one carries a reduction of large arguments that no pair needs)."""
    ...


@wp.func_native("""
#if defined(__CUDA_ARCH__)
return __expf(x);
#else
return expf(x);
#endif
""")
def exponential(x: float) -> float:
    """exp(x) for the bounded arguments of a pair's shape function, |x| < 10 (on a GPU: the
    hardware's, relative error below 1e-6)."""
    ...
