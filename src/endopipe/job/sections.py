"""Cross-sections of the filament families from the config's `materials` section.

The one place that turns the filament materials (E, diameters, Poisson's ratio, prestrain) into
what the element sets take: areas (um^2), second and polar moments (um^4), EA (pN), EI and GJ
(pN um^2) and the prestrain eps0 (1).  The topology JSON holds geometry only; the solver jobs
compute the sections here from the config they run with, so a material change reruns the
solves but not the cytoskeleton or the mesh.
"""
from __future__ import annotations

import math

from endopipe.config import ConfigError

#: Config section under `materials` of each truss family.
TRUSS_MATERIALS = {"AF": "actin_filament", "IF": "intermediate_filament", "AB": "actin_bundle"}


def filament_sections(materials: dict) -> dict:
    """Cross-section data of the four filament families from `cfg["materials"]`.

    Solid trusses: A = pi d^2 / 4.  MT tube: A = pi (do^2 - di^2) / 4,
    I = pi (do^4 - di^4) / 64, J = 2 I, G = E / (2 (1 + nu)).  E in Pa = pN/um^2, so E A is in pN.
    """
    def key(section, name):
        try:
            return float(materials[section][name])
        except (KeyError, TypeError):
            raise ConfigError([f"materials.{section}.{name} is missing from the config; add it "
                               "(see config/config.yaml)"]) from None

    def truss(section):
        e, d, eps0 = key(section, "youngs_modulus_Pa"), key(section, "diameter_um"), key(section, "prestrain")
        area = math.pi * d * d / 4.0
        return {"youngs_modulus_Pa": e, "diameter_um": d, "area_um2": area, "EA_pN": e * area,
                "prestrain": eps0, "tension_only": True}

    e = key("microtubule", "youngs_modulus_Pa")
    nu = key("microtubule", "poisson_ratio")
    do, di = key("microtubule", "outer_diameter_um"), key("microtubule", "inner_diameter_um")
    if not 0.0 <= di < do:
        raise ConfigError([f"materials.microtubule.inner_diameter_um = {di:g} must lie in "
                           f"[0, outer_diameter_um = {do:g})"])
    area = math.pi * (do**2 - di**2) / 4.0
    inertia = math.pi * (do**4 - di**4) / 64.0
    shear = e / (2.0 * (1.0 + nu))
    mt = {"youngs_modulus_Pa": e, "poisson_ratio": nu, "shear_modulus_Pa": shear,
          "outer_diameter_um": do, "inner_diameter_um": di, "area_um2": area,
          "second_moment_um4": inertia, "polar_moment_um4": 2.0 * inertia,
          "EA_pN": e * area, "EI_pN_um2": e * inertia, "GJ_pN_um2": shear * 2.0 * inertia}
    return {"MT": mt, **{fam: truss(section) for fam, section in TRUSS_MATERIALS.items()}}
