"""Standard random variables ("germs") of the Wiener-Askey scheme and their orthonormal polynomials.

Table 5.1 of the thesis pairs each continuous input distribution with the orthogonal polynomial family
whose weight function is (proportional to) the PDF of its *standard* random variable:

=============  ===================  =================================================  ===================
germ class     distribution         weight / PDF on the support                        polynomials
=============  ===================  =================================================  ===================
HermiteGerm    N(0, 1)              exp(-z^2/2)/sqrt(2 pi)  on (-inf, inf)             He_n (probabilists')
LegendreGerm   U(-1, 1)             1/2  on [-1, 1]                                    P_n
JacobiGerm     2 Beta(b+1, a+1) - 1 (1-z)^a (1+z)^b / norm  on [-1, 1]  (Eq. C.171)    P_n^(a, b) (Eq. C.172)
LaguerreGerm   Gamma(a+1, 1)        z^a exp(-z) / Gamma(a+1)  on [0, inf)              L_n^(a)
=============  ===================  =================================================  ===================

All polynomials returned by :meth:`Germ.orthonormal` are *orthonormal* with respect to the germ
probability measure, i.e. ``E[psi_m(Z) psi_n(Z)] = delta_mn`` (Eq. 5.121 with gamma_n = 1), which
makes the PCE mean the zeroth coefficient and the variance the sum of the squared other coefficients.
The raw polynomials are evaluated with :mod:`scipy.special` (``eval_hermitenorm``, ``eval_legendre``,
``eval_jacobi``, ``eval_genlaguerre``) and divided by the square root of their closed-form norms:

* Hermite:  E[He_n^2] = n!
* Legendre: E[P_n^2] = 1 / (2n + 1)
* Jacobi:   E[(P_n^(a,b))^2] = h_n^2 of Eq. (C.176),
  ``(a+1)_n (b+1)_n / (n! (2n+a+b+1) (a+b+2)_(n-1))`` (``(x)_n`` the rising factorial)
* Laguerre: E[(L_n^(a))^2] = Gamma(n+a+1) / (n! Gamma(a+1))

Roots of the order-``k`` polynomial (used for the collocation candidates of Sec. 5.3.2) come from the
``scipy.special.roots_*`` Gauss quadrature routines.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from functools import cached_property

import numpy as np
from scipy import special, stats

from ._rng import SeedLike, as_generator

__all__ = ["Germ", "HermiteGerm", "LegendreGerm", "JacobiGerm", "LaguerreGerm"]


class Germ(ABC):
    """A standard random variable of the Askey scheme together with its orthonormal polynomials.

    Attributes
    ----------
    family : str
        Polynomial family name (``"hermite"``, ``"legendre"``, ``"jacobi"``, ``"laguerre"``).
    frozen : scipy.stats frozen distribution
        The germ distribution (dimensionless).
    """

    family: str = ""

    @property
    @abstractmethod
    def frozen(self):
        """scipy.stats frozen distribution of the germ."""

    @abstractmethod
    def _raw(self, n: int, z: np.ndarray) -> np.ndarray:
        """Evaluate the (non-normalised) order-``n`` polynomial at ``z``."""

    @abstractmethod
    def norm_squared(self, n: int) -> float:
        """Return E[Q_n(Z)^2] of the raw order-``n`` polynomial (gamma_n of Eq. 5.123, probability weight).

        Parameters
        ----------
        n : int
            Polynomial order, ``n >= 0``.

        Returns
        -------
        float
        """

    @abstractmethod
    def _roots(self, k: int) -> np.ndarray:
        """Roots of the raw order-``k`` polynomial, ascending."""

    # ------------------------------------------------------------------ polynomials
    def orthonormal(self, z, max_degree: int) -> np.ndarray:
        """Evaluate the orthonormal polynomials psi_0 ... psi_p at germ values.

        Parameters
        ----------
        z : array_like, shape (m,)
            Germ values (dimensionless).
        max_degree : int
            Highest polynomial order ``p``.

        Returns
        -------
        numpy.ndarray, shape (m, p + 1)
            ``out[i, n] = psi_n(z_i)`` with ``E[psi_m psi_n] = delta_mn``.
        """
        z = np.asarray(z, dtype=float).reshape(-1)
        out = np.empty((z.size, max_degree + 1))
        for n in range(max_degree + 1):
            out[:, n] = self._raw(n, z) / np.sqrt(self.norm_squared(n))
        return out

    def roots(self, k: int) -> np.ndarray:
        """Roots of the order-``k`` polynomial of this family (Sec. 5.3.2 collocation candidates).

        Parameters
        ----------
        k : int
            Polynomial order, ``k >= 1`` (the thesis uses ``k = p + 1``).

        Returns
        -------
        numpy.ndarray, shape (k,)
            Real, simple roots in ascending order (dimensionless germ values).
        """
        if k < 1:
            raise ValueError("polynomial order for the roots must be >= 1")
        return np.sort(np.asarray(self._roots(k), dtype=float))

    # ------------------------------------------------------------------ probability
    @property
    def mean(self) -> float:
        """Mean of the germ (the "origin" of the standard space used in Sec. 5.3.2)."""
        return float(self.frozen.mean())

    def pdf(self, z) -> np.ndarray:
        """Germ probability density.

        Parameters
        ----------
        z : array_like
            Germ values.

        Returns
        -------
        numpy.ndarray
            Density, same shape as ``z``.
        """
        return self.frozen.pdf(z)

    def logpdf(self, z) -> np.ndarray:
        """Natural log of the germ density (same shape as ``z``)."""
        return self.frozen.logpdf(z)

    def cdf(self, z) -> np.ndarray:
        """Germ cumulative distribution function (same shape as ``z``)."""
        return self.frozen.cdf(z)

    def sf(self, z) -> np.ndarray:
        """Germ survival function ``1 - cdf`` (accurate in the upper tail)."""
        return self.frozen.sf(z)

    def ppf(self, q) -> np.ndarray:
        """Germ inverse CDF (quantile function) at probabilities ``q`` in [0, 1]."""
        return self.frozen.ppf(q)

    def isf(self, q) -> np.ndarray:
        """Germ inverse survival function (accurate in the upper tail)."""
        return self.frozen.isf(q)

    def sample(self, n: int, seed: SeedLike) -> np.ndarray:
        """Draw ``n`` germ samples.

        Parameters
        ----------
        n : int
            Number of samples.
        seed : int, SeedSequence or numpy.random.Generator
            Explicit seed (same seed, bit-identical samples).

        Returns
        -------
        numpy.ndarray, shape (n,)
        """
        rng = as_generator(seed, what="Germ.sample")
        return np.asarray(self.frozen.rvs(size=int(n), random_state=rng), dtype=float).reshape(-1)

    def __repr__(self) -> str:  # pragma: no cover - cosmetic
        return f"{type(self).__name__}()"

    def __eq__(self, other) -> bool:
        return type(self) is type(other) and self._params() == other._params()

    def __hash__(self) -> int:
        return hash((type(self).__name__, self._params()))

    def _params(self) -> tuple:
        return ()


class HermiteGerm(Germ):
    """Standard normal germ N(0, 1) with probabilists' Hermite polynomials He_n (Eqs. 5.127-5.130)."""

    family = "hermite"

    @cached_property
    def frozen(self):
        return stats.norm()

    def _raw(self, n, z):
        return special.eval_hermitenorm(n, z)

    def norm_squared(self, n):
        return float(special.factorial(n, exact=False))

    def _roots(self, k):
        return special.roots_hermitenorm(k)[0]


class LegendreGerm(Germ):
    """Uniform germ U(-1, 1) with Legendre polynomials P_n (Table 5.1)."""

    family = "legendre"

    @cached_property
    def frozen(self):
        return stats.uniform(loc=-1.0, scale=2.0)

    def _raw(self, n, z):
        return special.eval_legendre(n, z)

    def norm_squared(self, n):
        return 1.0 / (2.0 * n + 1.0)

    def _roots(self, k):
        return special.roots_legendre(k)[0]


class JacobiGerm(Germ):
    """Beta germ on [-1, 1] with weight (1-z)^alpha (1+z)^beta and Jacobi polynomials (App. C.1).

    Parameters
    ----------
    alpha : float
        Exponent of ``(1 - z)`` in Eq. (C.171), ``alpha > -1``.
    beta : float
        Exponent of ``(1 + z)`` in Eq. (C.171), ``beta > -1``.

    Notes
    -----
    This is the convention of Eq. (C.171) and of :func:`scipy.special.eval_jacobi`.  It is *not* the
    shape-parameter convention of Eq. (7.144)/Table 7.2: a Beta(a_s, b_s) variable on [0, 1]
    (PDF ~ x^(a_s-1) (1-x)^(b_s-1)) maps to ``z = 2x - 1`` with ``alpha = b_s - 1`` and
    ``beta = a_s - 1`` (note the swap); :class:`tire_fmu.uq.distributions.Beta` does this conversion.
    ``alpha = beta = 0`` is the Legendre germ.
    """

    family = "jacobi"

    def __init__(self, alpha: float, beta: float):
        if not (alpha > -1.0 and beta > -1.0):
            raise ValueError(f"Jacobi parameters must be > -1, got alpha={alpha}, beta={beta}")
        self.alpha = float(alpha)
        self.beta = float(beta)

    @cached_property
    def frozen(self):
        # (1-z)^alpha (1+z)^beta on [-1, 1]  <=>  z = 2u - 1 with u ~ Beta(beta + 1, alpha + 1)
        return stats.beta(self.beta + 1.0, self.alpha + 1.0, loc=-1.0, scale=2.0)

    def _raw(self, n, z):
        return special.eval_jacobi(n, self.alpha, self.beta, z)

    def norm_squared(self, n):
        # Eq. (C.176): h_n^2 = (a+1)_n (b+1)_n / (n! (2n+a+b+1) (a+b+2)_(n-1)), evaluated with log-gamma
        # functions; the n = 0 term is 1 by construction (probability weight), which also avoids the
        # 0/0 of (a+b+1)(a+b+2)_(-1) at a + b = -1 (Chebyshev case).
        if n == 0:
            return 1.0
        a, b = self.alpha, self.beta
        log_h = (
            special.gammaln(n + a + 1.0)
            + special.gammaln(n + b + 1.0)
            + special.gammaln(a + b + 2.0)
            - special.gammaln(a + 1.0)
            - special.gammaln(b + 1.0)
            - special.gammaln(n + a + b + 1.0)
            - special.gammaln(n + 1.0)
        )
        return float(np.exp(log_h) / (2.0 * n + a + b + 1.0))

    def _roots(self, k):
        return special.roots_jacobi(k, self.alpha, self.beta)[0]

    def _params(self):
        return (self.alpha, self.beta)

    def __repr__(self) -> str:  # pragma: no cover - cosmetic
        return f"JacobiGerm(alpha={self.alpha!r}, beta={self.beta!r})"


class LaguerreGerm(Germ):
    """Gamma germ Gamma(alpha + 1, scale 1) on [0, inf) with generalised Laguerre polynomials L_n^(alpha).

    Parameters
    ----------
    alpha : float
        Laguerre parameter, ``alpha > -1``; the gamma shape is ``alpha + 1``.
    """

    family = "laguerre"

    def __init__(self, alpha: float = 0.0):
        if not alpha > -1.0:
            raise ValueError(f"Laguerre parameter must be > -1, got {alpha}")
        self.alpha = float(alpha)

    @cached_property
    def frozen(self):
        return stats.gamma(self.alpha + 1.0)

    def _raw(self, n, z):
        return special.eval_genlaguerre(n, self.alpha, z)

    def norm_squared(self, n):
        a = self.alpha
        return float(np.exp(special.gammaln(n + a + 1.0) - special.gammaln(n + 1.0) - special.gammaln(a + 1.0)))

    def _roots(self, k):
        return special.roots_genlaguerre(k, self.alpha)[0]

    def _params(self):
        return (self.alpha,)

    def __repr__(self) -> str:  # pragma: no cover - cosmetic
        return f"LaguerreGerm(alpha={self.alpha!r})"
