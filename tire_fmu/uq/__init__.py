"""Model-agnostic uncertainty quantification: gPC / PCM, Monte Carlo and the Pearson system (Chs. 5, 7, App. C).

The package knows nothing about tires or FMUs: a *model* is any Python callable of the physical
inputs.  Typical use::

    from tire_fmu import uq

    joint = uq.JointDistribution({"EA": uq.Normal(4.603e7, 5e5), "p0": uq.Uniform(7.47e5, 9.13e5)})
    pce = uq.fit_pce(model, joint, order=3, method="pcm-indep")        # N + 1 model calls
    pce.mean, pce.std, pce.sobol_first(), pce.percentiles([5, 95])

or, evaluating the points elsewhere (e.g. a process pool / sweep runner)::

    design = uq.make_design(joint, order=5, method="lhs", n_points=84, seed=1)
    values = run_somewhere(design.physical_points)            # (n_points,) or (n_points, n_outputs)
    pce = uq.fit_pce_from_values(joint, 5, design.germ_points, values)

Modules
-------
``_rng``           explicit seeds (``as_generator``: same seed, bit-identical draws)
``germs``          Askey germs (Hermite, Legendre, Jacobi, Laguerre) and orthonormal 1-D polynomials
``distributions``  Normal, Uniform, Beta (Table 7.2 from mean/std/alpha/beta), Gamma, generic;
                   JointDistribution; InputMapping (several inputs driven by one germ, Sec. 7.3)
``dependence``     NatafJoint: dependent inputs by a Gaussian copula (Nataf transform) from independent germs
``polynomials``    total-degree multi-indices (Eq. 5.133) and design matrices (Eq. 5.137)
``collocation``    random, LHS, tensor-roots and PCM-Indep collocation points (Sec. 5.3.2)
``pce``            least-squares PCM fit (Eqs. 5.137-5.139), moments, Sobol, PDF, LOO / hold-out
``montecarlo``     seeded Monte Carlo reference
``pearson``        Pearson coefficients, type classification, Type I fit, diagram (Sec. 7.2, App. C.2)
``benchmarks``     Ishigami function with closed-form statistics
"""

from .benchmarks import ishigami, ishigami_reference
from ._rng import SeedLike, as_generator
from .collocation import (
    COLLOCATION_METHODS,
    METHOD_ALIASES,
    METHODS,
    CollocationDesign,
    collocation_method,
    collocation_points,
    lhs_points,
    make_design,
    pcm_indep_points,
    random_points,
    tensor_candidates,
)
from .distributions import (
    Beta,
    Distribution,
    Gamma,
    GenericDistribution,
    InputMapping,
    JointDistribution,
    Normal,
    Uniform,
    beta_support_from_moments,
)
from .dependence import (
    CORRELATION_MEASURES,
    NatafJoint,
    normal_from_kendall,
    normal_from_pearson,
    normal_from_spearman,
    pearson_from_normal,
    spearman_from_normal,
)
from .germs import Germ, HermiteGerm, JacobiGerm, LaguerreGerm, LegendreGerm
from .montecarlo import MonteCarloResult, monte_carlo
from .pce import PolynomialChaosExpansion, evaluate_model, fit_pce, fit_pce_from_values, least_squares
from .pearson import (
    PEARSON_TYPES,
    PearsonClassification,
    SampleMoments,
    classify_pearson,
    fit_pearson_type1,
    pearson_coefficients,
    pearson_kappa,
    pearson_ode_coefficients,
    pearson_type,
    pearson_type1_parameters,
    plot_pearson_diagram,
    sample_moments,
)
from .polynomials import OrthonormalBasis, n_terms, total_degree_indices

__all__ = [
    # germs
    "Germ", "HermiteGerm", "LegendreGerm", "JacobiGerm", "LaguerreGerm",
    # distributions
    "Distribution", "Normal", "Uniform", "Beta", "Gamma", "GenericDistribution", "JointDistribution",
    "InputMapping", "beta_support_from_moments",
    # dependence (Nataf transform / Gaussian copula)
    "NatafJoint", "CORRELATION_MEASURES", "normal_from_spearman", "spearman_from_normal", "normal_from_kendall",
    "pearson_from_normal", "normal_from_pearson",
    # bases
    "OrthonormalBasis", "n_terms", "total_degree_indices",
    # seeds
    "SeedLike", "as_generator",
    # collocation
    "COLLOCATION_METHODS", "METHODS", "METHOD_ALIASES", "collocation_method", "CollocationDesign", "make_design", "collocation_points", "random_points", "lhs_points",
    "tensor_candidates", "pcm_indep_points",
    # PCE
    "PolynomialChaosExpansion", "fit_pce", "fit_pce_from_values", "evaluate_model", "least_squares",
    # Monte Carlo
    "MonteCarloResult", "monte_carlo",
    # Pearson
    "PEARSON_TYPES", "SampleMoments", "PearsonClassification", "sample_moments", "pearson_coefficients",
    "pearson_kappa", "pearson_ode_coefficients", "pearson_type", "classify_pearson",
    "pearson_type1_parameters", "fit_pearson_type1", "plot_pearson_diagram",
    # benchmarks
    "ishigami", "ishigami_reference",
]
