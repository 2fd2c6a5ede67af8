"""The parameters every fluid scenario shares (``COMMON``) and the terms they switch on
(``fluid_terms``): the pressure, the viscosity, the density method, particle shifting and density
diffusion."""

from warpsph.params import Param, ParameterError
from warpsph.terms.continuity import Continuity
from warpsph.terms.density_diffusion import DensityDiffusion
from warpsph.terms.pressure import Pressure
from warpsph.terms.shifting import Shifting
from warpsph.terms.viscosity import Viscosity

COMMON = {  # parameters every fluid scenario shares
    "dim": Param(2, "", "spatial dimension", choices=(2, 3)),
    "kernel": Param("quintic", "", "smoothing kernel", choices=("quintic", "wendland_c2")),
    "h_over_dx": Param(1.0, "", "smoothing length / particle spacing", low=0.8, high=3.0),
    "mach": Param(0.1, "", "expected largest speed / sound speed", low=0.0, low_open=True, high=0.3),
    "eos": Param("linear", "", "equation of state", choices=("linear", "tait")),
    "density": Param("summation", "", "number density by summation (a density pass) or by the continuity "
                     "equation in the force pass (re-summed at every list build)", choices=("summation", "continuity")),
    "viscous_renormalise": Param(True, "", "scale mu so the viscous Laplacian is exact on the initial lattice"),
    "viscous_form": Param("morris", "", "the viscous pair force: along v_ij (morris: mu lap v, traction mu (n . grad) "
                          "v) or along r_ij (central: the symmetric stress and its torque, angular momentum conserved)",
                          choices=("morris", "central")),
    "dt": Param(0.0, "s", "fixed time step; 0 takes it from the stability limits", low=0.0),
    "shifting": Param(0.0, "", "particle-shifting coefficient A (du = -A h v_max grad C; 2 is usual); 0: off",
                      low=0.0, high=10.0),
    "delta": Param(0.0, "", "density-diffusion coefficient delta (0.1 is usual; needs density = continuity); 0: off",
                   low=0.0, high=1.0),
}


def fluid_terms(p: dict, *, nu: float, p_background: float = 0.0, free_surface: bool = True) -> list:
    """The terms of the COMMON parameters: pressure (``eos``), viscosity (``nu`` [m^2/s], none at
    0; ``viscous_renormalise``, ``viscous_form``), the density method (``density``) and, where their coefficients
    are > 0, particle shifting (``shifting``; ``free_surface``: whether the scene may have one)
    and density diffusion (``delta``)."""
    terms = [Pressure(eos=p["eos"], p_background=p_background)]
    if nu > 0:
        terms.append(Viscosity(nu=nu, renormalise=p["viscous_renormalise"], central=p["viscous_form"] == "central"))
    if p["density"] == "continuity":
        terms.append(Continuity())
    if p["shifting"] > 0:
        terms.append(Shifting(coefficient=p["shifting"], free_surface=free_surface))
    if p["delta"] > 0:
        if p["density"] != "continuity":
            raise ParameterError(f"parameter 'delta' = {p['delta']!r}: density diffusion acts on the continuity "
                                 "equation; set density = continuity, or delta = 0")
        terms.append(DensityDiffusion(delta=p["delta"]))
    return terms
