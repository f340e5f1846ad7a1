"""Parameter sets as data: the coupled 2D ring model (:mod:`.sets`) and the 3D ring of Ch. 2 (:mod:`.ring3d`).

Both share the specification type, value checks and TOML reader of :mod:`.spec`; :mod:`.tir` reads and writes
the 2D set as a TeimOrbit ``.tir`` tire property file (and maps an MF 6.1 / MF-Swift file onto it).  The TOML files of the
built-in sets are in ``data/``, named after their source in the thesis.
"""

from .sets import (APPENDED_PARAMETERS, BUILTIN_SETS, DEFAULT_SET, OPTIONAL_DEFAULTS, PARAMETER_SPECS, TREAD_STIFFNESS_REFERENCE_NODES,
                   TireParameters, check_coupling, coupling_margin, load_parameter_set, n1_translation_stiffness,
                   validate_values, write_parameter_set)
from .spec import ParameterError, ParameterSchema, ParameterSpec
from .tir import TirError, TirReport, load_tir, tir_parameters, write_tir  # registers the .tir reader

__all__ = ["APPENDED_PARAMETERS", "BUILTIN_SETS", "DEFAULT_SET", "OPTIONAL_DEFAULTS", "PARAMETER_SPECS", "TREAD_STIFFNESS_REFERENCE_NODES",
           "ParameterError", "ParameterSchema", "ParameterSpec", "TireParameters", "check_coupling",
           "coupling_margin", "load_parameter_set", "n1_translation_stiffness", "validate_values",
           "write_parameter_set", "TirError", "TirReport", "load_tir", "tir_parameters", "write_tir"]
