"""Input distributions, their Askey germs and iso-probabilistic transforms; joints and shared-germ mappings.

Every :class:`Distribution` is attached to a standard random variable (its *germ*, see
:mod:`tire_fmu.uq.germs`) and exposes the iso-probabilistic transform ``x = T(z)`` from the germ value
``z`` to the physical value ``x`` (Sec. 5.3.1: collocation points are chosen in the zeta-space and
transformed to the X-space before the model is called).  For the Askey pairs of Table 5.1 the transform
is affine:

============  =====================  ===============================  ==========================
class         physical law           germ                             transform x = T(z)
============  =====================  ===============================  ==========================
Normal        N(mu, sigma^2)         Hermite, N(0, 1)                 mu + sigma z
Uniform       U(low, high)           Legendre, U(-1, 1)               (low+high)/2 + (high-low)/2 z
Beta          Beta(alpha, beta) on   Jacobi(beta-1, alpha-1) on       a + (b - a)(1 + z)/2
              [a, b] (Eq. 7.144)     [-1, 1] (Eq. C.171)
Gamma         Gamma(k, theta) + loc  Laguerre(k - 1), Gamma(k, 1)     loc + theta z
============  =====================  ===============================  ==========================

:class:`GenericDistribution` wraps any scipy.stats continuous law with a chosen germ through the
general transform ``x = F_X^-1(F_Z(z))`` (not polynomial, so the expansion converges more slowly).

Beta inputs of Table 7.2 (mean, std, alpha, beta) -> support [a, b]
------------------------------------------------------------------
Table 7.2 gives, for F_z, RRoc and RRoc1H, the mean ``mu``, the standard deviation ``sigma`` and the
shape parameters ``alpha``, ``beta`` of Eq. (7.144) (PDF ~ u^(alpha-1) (1-u)^(beta-1) on [0, 1]) but not
the support of the four-parameter beta law actually fitted.  With ``u = (x - a)/(b - a)``,

    mu      = a + (b - a) alpha / (alpha + beta)
    sigma^2 = (b - a)^2 alpha beta / ((alpha + beta)^2 (alpha + beta + 1))

so, with ``s = alpha + beta``,

    b - a = sigma s sqrt((s + 1) / (alpha beta)),   a = mu - (b - a) alpha / s,   b = a + (b - a).

(:meth:`Beta.from_moments`).  For Table 7.2 this gives F_z in [3702.2, 4058.1] (N), RRoc in
[0.1270, 0.7301] and RRoc1H in [-0.0129, 0.4498] (mm, units not stated in the thesis).  Gap in the
thesis: the RRoc1H support reaches slightly below zero although a harmonic amplitude is non-negative,
so the tabulated (rounded) moments and shapes are not exactly those of a law on [0, b]; callers that
need a non-negative amplitude must clip or re-fit.  We take alpha as the exponent attached to the
lower end ``a`` (the Eq. 7.144 convention); the thesis does not say so explicitly.

Shared random sources (Sec. 7.3)
--------------------------------
The dimension of the germ vector is the number of independent random *sources* (Sec. 5.1.2): RRoc
and RRoc1H are two physical inputs driven by one germ.  :class:`JointDistribution` holds the
independent sources (each with its germ and basis); :class:`InputMapping` then produces the named
physical inputs, several of which may be functions of the same germ, e.g. RRoc1H = F_RRoc1H^-1(F(z_RRoc)).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import cached_property
from typing import Any

import numpy as np
from scipy import stats

from ._rng import SeedLike, as_generator
from .germs import Germ, HermiteGerm, JacobiGerm, LaguerreGerm, LegendreGerm

__all__ = [
    "Distribution",
    "Normal",
    "Uniform",
    "Beta",
    "Gamma",
    "GenericDistribution",
    "JointDistribution",
    "InputMapping",
    "beta_support_from_moments",
]


def beta_support_from_moments(mean: float, std: float, alpha: float, beta: float) -> tuple[float, float]:
    """Support [a, b] of a four-parameter beta law from its mean, standard deviation and shapes.

    Closed form used for Table 7.2 (see module docstring).

    Parameters
    ----------
    mean : float
        Mean ``mu`` of the physical variable (physical unit).
    std : float
        Standard deviation ``sigma > 0`` (physical unit).
    alpha, beta : float
        Shape parameters of Eq. (7.144), both ``> 0``; ``alpha`` belongs to the lower end ``a``.

    Returns
    -------
    (a, b) : tuple of float
        Lower and upper bound (physical unit).
    """
    if not (std > 0 and alpha > 0 and beta > 0):
        raise ValueError("need std > 0, alpha > 0 and beta > 0")
    s = alpha + beta
    width = std * s * np.sqrt((s + 1.0) / (alpha * beta))
    a = mean - width * alpha / s
    return float(a), float(a + width)


class Distribution:
    """A one-dimensional input distribution attached to an Askey germ.

    Subclasses set ``germ`` (a :class:`~tire_fmu.uq.germs.Germ`) and the affine map
    ``x = shift + scale * z`` (or override :meth:`from_germ` / :meth:`to_germ`).

    Attributes
    ----------
    germ : Germ
        The standard random variable and its orthonormal polynomial family.
    frozen : scipy.stats frozen distribution
        The physical law.
    """

    germ: Germ
    _shift: float = 0.0
    _scale: float = 1.0

    # -- transforms ------------------------------------------------------------
    def from_germ(self, z) -> np.ndarray:
        """Iso-probabilistic transform from germ values to physical values.

        Parameters
        ----------
        z : array_like
            Germ values (dimensionless), any shape.

        Returns
        -------
        numpy.ndarray
            Physical values, same shape as ``z`` (physical unit of the input).
        """
        return self._shift + self._scale * np.asarray(z, dtype=float)

    def to_germ(self, x) -> np.ndarray:
        """Inverse iso-probabilistic transform, physical value -> germ value (same shape as ``x``)."""
        return (np.asarray(x, dtype=float) - self._shift) / self._scale

    # -- probability -----------------------------------------------------------
    @cached_property
    def frozen(self):
        """scipy.stats frozen distribution of the physical variable."""
        return self._make_frozen()

    def _make_frozen(self):  # pragma: no cover - overridden
        raise NotImplementedError

    def pdf(self, x) -> np.ndarray:
        """Probability density of the physical variable (1/unit), same shape as ``x``."""
        return self.frozen.pdf(x)

    def cdf(self, x) -> np.ndarray:
        """Cumulative distribution function of the physical variable, same shape as ``x``."""
        return self.frozen.cdf(x)

    def ppf(self, q) -> np.ndarray:
        """Quantile function: physical value at probability ``q`` in [0, 1] (same shape as ``q``)."""
        return self.from_germ(self.germ.ppf(q))

    def isf(self, q) -> np.ndarray:
        """Inverse survival function: physical value exceeded with probability ``q`` (accurate tails)."""
        return self.from_germ(self.germ.isf(q))

    def sample(self, n: int, seed: SeedLike) -> np.ndarray:
        """Draw ``n`` samples of the physical variable.

        Samples are drawn on the germ and transformed (:meth:`from_germ`).

        Parameters
        ----------
        n : int
            Number of samples.
        seed : int, SeedSequence or numpy.random.Generator
            Explicit seed; same seed, bit-identical samples.

        Returns
        -------
        numpy.ndarray, shape (n,)
        """
        return self.from_germ(self.germ.sample(n, as_generator(seed, what="Distribution.sample")))

    @property
    def mean(self) -> float:
        """Mean of the physical variable (physical unit)."""
        return float(self.frozen.mean())

    @property
    def std(self) -> float:
        """Standard deviation of the physical variable (physical unit)."""
        return float(self.frozen.std())

    @property
    def var(self) -> float:
        """Variance of the physical variable (unit^2)."""
        return float(self.frozen.var())


class Normal(Distribution):
    """Normal law N(mean, std^2) -> Hermite germ; ``x = mean + std z``.

    Parameters
    ----------
    mean : float
        Mean (physical unit).
    std : float
        Standard deviation, ``> 0`` (physical unit).  Note: the thesis writes N(mu, sigma^2) with the
        *variance* as second argument (Table 6.1 caption); this class takes the standard deviation.
    """

    def __init__(self, mean: float, std: float):
        if not std > 0:
            raise ValueError("std must be > 0")
        self.germ = HermiteGerm()
        self._shift, self._scale = float(mean), float(std)

    def _make_frozen(self):
        return stats.norm(loc=self._shift, scale=self._scale)

    def __repr__(self) -> str:
        return f"Normal(mean={self._shift!r}, std={self._scale!r})"


class Uniform(Distribution):
    """Uniform law U(low, high) -> Legendre germ on [-1, 1]; ``x = (low+high)/2 + (high-low)/2 z``.

    Parameters
    ----------
    low, high : float
        Bounds, ``low < high`` (physical unit).
    """

    def __init__(self, low: float, high: float):
        if not high > low:
            raise ValueError("need high > low")
        self.low, self.high = float(low), float(high)
        self.germ = LegendreGerm()
        self._shift, self._scale = 0.5 * (self.low + self.high), 0.5 * (self.high - self.low)

    @classmethod
    def from_moments(cls, mean: float, std: float) -> Uniform:
        """Uniform law with the given mean and standard deviation (half width sqrt(3) std)."""
        half = np.sqrt(3.0) * std
        return cls(mean - half, mean + half)

    def _make_frozen(self):
        return stats.uniform(loc=self.low, scale=self.high - self.low)

    def __repr__(self) -> str:
        return f"Uniform(low={self.low!r}, high={self.high!r})"


class Beta(Distribution):
    """Four-parameter beta law on [a, b] (Eq. 7.144 shapes) -> Jacobi germ (App. C.1).

    ``u = (x - a)/(b - a)`` has PDF u^(alpha-1) (1-u)^(beta-1) / B(alpha, beta) (Eq. 7.144); the germ is
    ``z = 2u - 1`` with Jacobi parameters ``(alpha_J, beta_J) = (beta - 1, alpha - 1)`` of Eq. (C.171);
    ``x = a + (b - a)(1 + z)/2``.

    Parameters
    ----------
    alpha, beta : float
        Shape parameters of Eq. (7.144), ``> 0`` (alpha attached to the lower end ``a``).
    a, b : float
        Support, ``a < b`` (physical unit).  Use :meth:`from_moments` for Table 7.2 data.
    """

    def __init__(self, alpha: float, beta: float, a: float = 0.0, b: float = 1.0):
        if not (alpha > 0 and beta > 0):
            raise ValueError("beta shape parameters must be > 0")
        if not b > a:
            raise ValueError("need b > a")
        self.alpha, self.beta = float(alpha), float(beta)
        self.a, self.b = float(a), float(b)
        self.germ = JacobiGerm(self.beta - 1.0, self.alpha - 1.0)
        self._shift, self._scale = 0.5 * (self.a + self.b), 0.5 * (self.b - self.a)

    @classmethod
    def from_moments(cls, mean: float, std: float, alpha: float, beta: float) -> Beta:
        """Build the beta law of Table 7.2 from (mean, std, alpha, beta).

        Parameters
        ----------
        mean : float
            Mean (physical unit).
        std : float
            Standard deviation (physical unit).
        alpha, beta : float
            Shape parameters of Eq. (7.144).

        Returns
        -------
        Beta
            With support from :func:`beta_support_from_moments`.
        """
        a, b = beta_support_from_moments(mean, std, alpha, beta)
        return cls(alpha, beta, a, b)

    def _make_frozen(self):
        return stats.beta(self.alpha, self.beta, loc=self.a, scale=self.b - self.a)

    def __repr__(self) -> str:
        return f"Beta(alpha={self.alpha!r}, beta={self.beta!r}, a={self.a!r}, b={self.b!r})"


class Gamma(Distribution):
    """Gamma law with shape ``k``, scale ``theta`` and location ``loc`` -> Laguerre germ L^(k-1).

    ``x = loc + theta z`` with ``z ~ Gamma(k, 1)``.

    Parameters
    ----------
    shape : float
        Shape ``k > 0`` (dimensionless).
    scale : float
        Scale ``theta > 0`` (physical unit).
    loc : float
        Lower bound of the support (physical unit).
    """

    def __init__(self, shape: float, scale: float = 1.0, loc: float = 0.0):
        if not (shape > 0 and scale > 0):
            raise ValueError("gamma shape and scale must be > 0")
        self.shape, self.scale, self.loc = float(shape), float(scale), float(loc)
        self.germ = LaguerreGerm(self.shape - 1.0)
        self._shift, self._scale = self.loc, self.scale

    @classmethod
    def from_moments(cls, mean: float, std: float, loc: float = 0.0) -> Gamma:
        """Gamma law with the given mean and standard deviation above ``loc``."""
        m = mean - loc
        if not (m > 0 and std > 0):
            raise ValueError("need mean > loc and std > 0")
        return cls(shape=(m / std) ** 2, scale=std**2 / m, loc=loc)

    def _make_frozen(self):
        return stats.gamma(self.shape, loc=self.loc, scale=self.scale)

    def __repr__(self) -> str:
        return f"Gamma(shape={self.shape!r}, scale={self.scale!r}, loc={self.loc!r})"


class GenericDistribution(Distribution):
    """Any scipy.stats continuous law attached to a chosen germ via ``x = F_X^-1(F_Z(z))``.

    Parameters
    ----------
    frozen : scipy.stats frozen continuous distribution
        The physical law (e.g. ``scipy.stats.lognorm(0.2, scale=3.0)``).
    germ : Germ
        Germ used for the expansion (default Hermite).  The transform is not polynomial, so the PCE
        of even a linear model is an infinite series (slower convergence, Sec. 5.1.2).
    """

    def __init__(self, frozen, germ: Germ | None = None):
        self._frozen_law = frozen
        self.germ = germ if germ is not None else HermiteGerm()

    def _make_frozen(self):
        return self._frozen_law

    def from_germ(self, z) -> np.ndarray:
        z = np.asarray(z, dtype=float)
        # Use the CDF below the germ median and the survival function above it (tail accuracy).
        med = float(self.germ.ppf(0.5))
        lower = z <= med
        out = np.empty_like(z)
        out[lower] = self.frozen.ppf(self.germ.cdf(z[lower]))
        out[~lower] = self.frozen.isf(self.germ.sf(z[~lower]))
        return out

    def to_germ(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        med = float(self.frozen.ppf(0.5))
        lower = x <= med
        out = np.empty_like(x)
        out[lower] = self.germ.ppf(self.frozen.cdf(x[lower]))
        out[~lower] = self.germ.isf(self.frozen.sf(x[~lower]))
        return out

    def ppf(self, q) -> np.ndarray:
        return self.frozen.ppf(q)

    def isf(self, q) -> np.ndarray:
        return self.frozen.isf(q)

    def __repr__(self) -> str:
        return f"GenericDistribution({self._frozen_law!r}, germ={self.germ!r})"


class JointDistribution:
    """Joint law of independent inputs (random sources), each with its own germ.

    Parameters
    ----------
    marginals : mapping name -> Distribution, or sequence of Distribution
        The independent sources, in order.
    names : sequence of str, optional
        Names when ``marginals`` is a sequence (default ``x0, x1, ...``).

    Attributes
    ----------
    names : tuple of str
    marginals : tuple of Distribution
    germs : tuple of Germ
    n_dim : int
        Number of independent sources = dimension ``n`` of the germ vector (Eq. 5.133).
    """

    def __init__(self, marginals: Mapping[str, Distribution] | Sequence[Distribution], names: Sequence[str] | None = None):
        if isinstance(marginals, Mapping):
            if names is not None:
                raise ValueError("give names either as mapping keys or via names=, not both")
            names = list(marginals.keys())
            marginals = list(marginals.values())
        else:
            marginals = list(marginals)
            names = [f"x{i}" for i in range(len(marginals))] if names is None else list(names)
        if len(names) != len(marginals) or len(marginals) == 0:
            raise ValueError("need one name per marginal and at least one marginal")
        if len(set(names)) != len(names):
            raise ValueError("marginal names must be unique")
        for m in marginals:
            if not isinstance(m, Distribution):
                raise TypeError(f"marginal {m!r} is not a tire_fmu.uq Distribution")
        self.names = tuple(str(n) for n in names)
        self.marginals = tuple(marginals)
        self.germs = tuple(m.germ for m in self.marginals)
        self.n_dim = len(self.marginals)

    def __getitem__(self, name: str) -> Distribution:
        return self.marginals[self.index(name)]

    def index(self, name: str | int) -> int:
        """Column index of a source given its name (or an int index, returned unchanged)."""
        if isinstance(name, (int, np.integer)):
            if not 0 <= int(name) < self.n_dim:
                raise IndexError(name)
            return int(name)
        return self.names.index(name)

    def _check(self, a, what: str) -> np.ndarray:
        a = np.asarray(a, dtype=float)
        if a.ndim == 1 and self.n_dim == 1:
            a = a[:, None]
        if a.ndim == 1 and a.size == self.n_dim:
            a = a[None, :]
        if a.ndim != 2 or a.shape[1] != self.n_dim:
            raise ValueError(f"{what} must have shape (n_points, {self.n_dim}), got {a.shape}")
        return a

    def from_germ(self, z) -> np.ndarray:
        """Transform germ points to physical points column by column.

        Parameters
        ----------
        z : array_like, shape (n_points, n_dim)
            Germ points.

        Returns
        -------
        numpy.ndarray, shape (n_points, n_dim)
            Physical points (units of each marginal).
        """
        z = self._check(z, "z")
        return np.column_stack([m.from_germ(z[:, j]) for j, m in enumerate(self.marginals)])

    def to_germ(self, x) -> np.ndarray:
        """Transform physical points, shape (n_points, n_dim), to germ points (same shape)."""
        x = self._check(x, "x")
        return np.column_stack([m.to_germ(x[:, j]) for j, m in enumerate(self.marginals)])

    def sample_germ(self, n: int, seed: SeedLike) -> np.ndarray:
        """Draw ``n`` independent germ vectors.

        Parameters
        ----------
        n : int
            Number of samples.
        seed : int, SeedSequence or numpy.random.Generator
            Explicit seed; the columns are drawn in order from one generator (bit-identical for a
            given seed).

        Returns
        -------
        numpy.ndarray, shape (n, n_dim)
        """
        rng = as_generator(seed, what="JointDistribution.sample_germ")
        return np.column_stack([g.sample(n, rng) for g in self.germs])

    def sample(self, n: int, seed: SeedLike) -> np.ndarray:
        """Draw ``n`` physical sample vectors, shape (n, n_dim) (see :meth:`sample_germ`)."""
        return self.from_germ(self.sample_germ(n, seed))

    def germ_logpdf(self, z) -> np.ndarray:
        """Log of the joint germ density; ``z`` shape (n_points, n_dim) -> (n_points,)."""
        z = self._check(z, "z")
        return np.sum([g.logpdf(z[:, j]) for j, g in enumerate(self.germs)], axis=0)

    def pdf(self, x) -> np.ndarray:
        """Joint physical density prod_j pdf_j(x_j); ``x`` shape (n_points, n_dim) -> (n_points,)."""
        x = self._check(x, "x")
        return np.prod([m.pdf(x[:, j]) for j, m in enumerate(self.marginals)], axis=0)

    @property
    def germ_mean(self) -> np.ndarray:
        """Mean of the germ vector, shape (n_dim,) (the "origin" of Sec. 5.3.2)."""
        return np.array([g.mean for g in self.germs])

    @property
    def mean(self) -> np.ndarray:
        """Mean of the physical vector, shape (n_dim,)."""
        return np.array([m.mean for m in self.marginals])

    @property
    def std(self) -> np.ndarray:
        """Standard deviation of the physical vector, shape (n_dim,)."""
        return np.array([m.std for m in self.marginals])

    def __repr__(self) -> str:
        inner = ", ".join(f"{n!r}: {m!r}" for n, m in zip(self.names, self.marginals))
        return f"JointDistribution({{{inner}}})"


class InputMapping:
    """Produce named physical model inputs from germ points; several inputs may share one germ.

    Parameters
    ----------
    joint : JointDistribution
        The independent random sources (one germ each).
    outputs : mapping name -> spec, optional
        One entry per physical input, in model order.  A spec is one of

        * ``"src"`` (a source name or index): the source's own physical value, column ``src`` of
          ``joint.from_germ(z)`` (``joint["src"].from_germ(z_src)`` for independent sources; the Nataf map of a
          :class:`~tire_fmu.uq.dependence.NatafJoint`);
        * ``("src", dist)`` with a :class:`Distribution` ``dist``: the value with law ``dist``
          driven by the same germ, ``dist.ppf(F_src(z_src))`` (comonotone, iso-probabilistic; this
          is how Sec. 7.3 drives RRoc and RRoc1H from one source);
        * ``("src", f)`` or ``(("src1", "src2", ...), f)`` with a callable ``f``: ``f(z_src1, ...)``
          of the *germ* values (arrays of shape (n_points,)), returning shape (n_points,).

        Default: every source mapped to itself.

    Attributes
    ----------
    names : tuple of str
        Physical input names (column order of :meth:`to_array`).

    Examples
    --------
    Sec. 7.3 / Table 7.2 (two germs, three physical inputs)::

        sources = JointDistribution({"Fz": Beta.from_moments(3921.5, 86.856, 1.83, 1.14),
                                     "RRoc": Beta.from_moments(0.3207, 0.0877, 2.99, 6.32)})
        inputs = InputMapping(sources, {"Fz": "Fz", "RRoc": "RRoc",
                                        "RRoc1H": ("RRoc", Beta.from_moments(0.1788, 0.0870, 2.43, 3.44))})
    """

    def __init__(self, joint: JointDistribution, outputs: Mapping[str, Any] | None = None):
        self.joint = joint
        if outputs is None:
            outputs = {n: n for n in joint.names}
        self._specs: list[tuple[tuple[int, ...], Any]] = []
        for name, spec in outputs.items():
            if isinstance(spec, (str, int, np.integer)):
                self._specs.append(((joint.index(spec),), None))
                continue
            if not (isinstance(spec, tuple) and len(spec) == 2):
                raise TypeError(f"bad mapping spec for {name!r}: {spec!r}")
            src, target = spec
            srcs = (src,) if isinstance(src, (str, int, np.integer)) else tuple(src)
            idx = tuple(joint.index(s) for s in srcs)
            if isinstance(target, Distribution):
                if len(idx) != 1:
                    raise ValueError(f"{name!r}: a target Distribution needs exactly one source")
            elif not callable(target):
                raise TypeError(f"{name!r}: target must be a Distribution or a callable")
            self._specs.append((idx, target))
        self.names = tuple(str(n) for n in outputs.keys())

    @property
    def n_inputs(self) -> int:
        """Number of physical inputs produced."""
        return len(self.names)

    def to_array(self, z) -> np.ndarray:
        """Physical inputs at germ points.

        Parameters
        ----------
        z : array_like, shape (n_points, joint.n_dim)
            Germ points.

        Returns
        -------
        numpy.ndarray, shape (n_points, n_inputs)
            Columns in the order of :attr:`names` (physical units of each input).
        """
        z = self.joint._check(z, "z")
        cols = []
        own = None     # the sources' own physical values, by the joint's map (a dependent joint: its Nataf map)
        for idx, target in self._specs:
            if target is None:
                own = self.joint.from_germ(z) if own is None else own
                cols.append(own[:, idx[0]])
            elif isinstance(target, Distribution):
                j = idx[0]
                g = self.joint.germs[j]
                zj = z[:, j]
                col = np.empty_like(zj)
                low = zj <= float(g.ppf(0.5))
                col[low] = target.ppf(g.cdf(zj[low]))
                col[~low] = target.isf(g.sf(zj[~low]))
                cols.append(col)
            else:
                col = np.asarray(target(*(z[:, j] for j in idx)), dtype=float).reshape(-1)
                if col.size != z.shape[0]:
                    raise ValueError("mapping callable must return one value per point")
                cols.append(col)
        return np.column_stack(cols)

    __call__ = to_array

    def to_dicts(self, z) -> list[dict[str, float]]:
        """Physical inputs at germ points as one ``{name: value}`` dict per point (len n_points)."""
        arr = self.to_array(z)
        return [dict(zip(self.names, map(float, row))) for row in arr]

    def __repr__(self) -> str:
        return f"InputMapping(names={self.names!r})"
