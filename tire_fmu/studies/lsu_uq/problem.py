"""The stochastic LSU problem of thesis Ch. 7: Table 7.2 inputs, their germs, and the model settings.

Inputs (Sec. 7.2, Table 7.2): the test load F_z [N], the radial run-out of the centre line RRoc [mm] and
its first harmonic RRoc1H [mm], each a four-parameter beta law (Eq. 7.144) given by mean, standard
deviation and the shapes alpha, beta; the support [a, b] follows from them (:meth:`tire_fmu.uq.Beta.from_moments`):

========  ==========  ==========  ======  ======  ========================
input     mean        std         alpha   beta    support [a, b]
========  ==========  ==========  ======  ======  ========================
F_z       3921.5 N    86.856 N    1.83    1.14    [3702.24, 4058.09] N
RRoc      0.3207 mm   0.0877 mm   2.99    6.32    [0.12701, 0.73010] mm
RRoc1H    0.1788 mm   0.0870 mm   2.43    3.44    [-0.01286, 0.45011] mm
========  ==========  ==========  ======  ======  ========================

RRoc and RRoc1H share one random source (Sec. 7.3): they are driven by the *same* standard variable
(the Jacobi germ of RRoc), RRoc1H = F_RRoc1H^-1(F_RRoc(RRoc)) (comonotone, :class:`tire_fmu.uq.InputMapping`),
so the germ vector has n = 2 dimensions (F_z, RRoc) and a 5th-order total-degree gPC has
N + 1 = (2 + 5)! / (2! 5!) = 21 coefficients (Eq. 5.133); the Jacobi polynomials of App. C.1 are the basis.

Two gaps of the thesis and how they are closed here:

- *RRoc1H's support starts below zero* (a = -0.0129 mm): the tabulated, rounded moments and shapes are
  not those of a law on [0, b].  A peak-to-peak amplitude cannot be negative, so RRoc1H is **clipped to
  0** (``max(RRoc1H, 0)``); this affects P(RRoc1H < 0) = 0.16 % of the law.  The number of clipped points
  of each design is reported (``rroc1h_clipped_to_zero``).
- *RRoc1H > RRoc* would be an impossible profile (a profile's peak-to-peak is at least that of its first
  harmonic).  Under the comonotone mapping of Table 7.2 it cannot happen (RRoc1H / RRoc <= 0.70 over the
  whole range), but other inputs (e.g. the Fig. 7.10 assumption, RRoc1H with the law of RRoc, or edited
  tables) can produce it: RRoc1H is then **clipped to RRoc** (the profile is a pure first harmonic) and
  counted (``rroc1h_clipped_to_rroc``).

Dependence of RRoc and RRoc1H (``[uq.dependence]``, issue 24): ``model = "comonotone"`` is Sec. 7.3's one germ
(above); ``model = "gaussian_copula"`` joins the two Table 7.2 marginals by a Gaussian copula of Spearman
correlation ``rank_correlation`` (:class:`tire_fmu.uq.NatafJoint`): RRoc1H then has a germ of its own (its
Jacobi germ), the germ vector has n = 3 dimensions (F_z, RRoc, RRoc1H; 56 terms at order 5), the collocation
points and Monte Carlo samples are drawn in that independent germ space and the Nataf map gives the inputs.
F_z stays independent of both.  The estimate of the correlation is in :mod:`.dependence`.

Variance levels (Fig. 7.11): every input range shrunk to a fraction L about its mean with the shapes kept:
a' = mu - L (mu - a), b' = mu + L (b - mu), so std' = L std (:func:`beta_input`).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ... import uq
from ...physics.runout import AMPLITUDE_LAWS, DEFAULT_AMPLITUDE_LAW
from ...scenarios import schema as sc
from ...scenarios.lsu import TABLES as LSU_TABLES

#: Table 7.2: mean, standard deviation, alpha, beta of the beta laws (F_z in N, RRoc and RRoc1H in mm).
TABLE_7_2 = {
    "Fz": {"mean": 3921.5, "std": 86.856, "alpha": 1.83, "beta": 1.14, "unit": "N"},
    "RRoc": {"mean": 0.3207, "std": 0.0877, "alpha": 2.99, "beta": 6.32, "unit": "mm"},
    "RRoc1H": {"mean": 0.1788, "std": 0.0870, "alpha": 2.43, "beta": 3.44, "unit": "mm", "source": "RRoc"},
}

#: RFV of the 200 measured tires (Table 7.3, first row) [N].
MEASUREMENT = {"RFV_mean_N": 43.77, "RFV_std_N": 13.46}

INPUT_NAMES = ("Fz", "RRoc", "RRoc1H")

#: Dependence models of RRoc and RRoc1H (module docstring).
DEPENDENCE_MODELS = ("comonotone", "gaussian_copula")
INPUT_KEYS = {"Fz": "Fz_N", "RRoc": "RRoc_mm", "RRoc1H": "RRoc1H_mm"}
OUTPUTS = ("RFV", "RFV1H")

#: Design methods of a sweep: the collocation methods of :data:`tire_fmu.uq.COLLOCATION_METHODS` and Monte
#: Carlo on the model itself (sample statistics, no expansion).
MONTE_CARLO = "mcs"
SWEEP_METHODS = (*uq.METHODS, MONTE_CARLO)

#: Point models by their ``[uq] model`` name (any other value is taken as ``"module:function"``).
MODELS = {"lsu": "tire_fmu.studies.lsu_uq.point_model:lsu_point_model",
          "stand_in": "tire_fmu.studies.lsu_uq.point_model:stand_in_model"}


def sweep_method(name: str) -> str:
    """The registry name of a sweep's design method: ``mcs`` or a collocation method (aliases resolved)."""
    if str(name).lower() == MONTE_CARLO:
        return MONTE_CARLO
    try:
        return uq.collocation_method(name)
    except ValueError:
        raise ValueError(f"unknown method {name!r}: one of {', '.join(SWEEP_METHODS)}") from None


def beta_input(entry: dict, level: float = 1.0) -> uq.Beta:
    """Four-parameter beta law of a Table 7.2 row, its range optionally scaled about the mean (Fig. 7.11).

    Args:
        entry: ``{"mean", "std", "alpha", "beta"}`` (physical unit).
        level: fraction of the original range kept, in (0, 1]: a' = mu - level (mu - a), b' = mu + level (b - mu);
            the shapes are kept, so std' = level std.

    Returns:
        uq.Beta on [a', b'].
    """
    if not 0 < level <= 1.0 + 1e-12:
        raise ValueError(f"variance level {level!r} must be in (0, 1]")
    b0 = uq.Beta.from_moments(float(entry["mean"]), float(entry["std"]), float(entry["alpha"]), float(entry["beta"]))
    mu = float(entry["mean"])
    return uq.Beta(b0.alpha, b0.beta, mu - level * (mu - b0.a), mu + level * (b0.b - mu))


@dataclass
class LsuUqProblem:
    """The stochastic LSU problem of one scenario: inputs, germs, model settings.

    Attributes:
        spec: the scenario dict (kind ``lsu_uq``).
        settings: FMU-style model settings of the LSU rig (:func:`tire_fmu.scenarios.lsu.lsu_settings`).
        run: LSU run settings (load, speed, revolutions, filter).
        entries: the Table 7.2 rows in use (``[uq.inputs]``).
        level: variance level (1 = Table 7.2 ranges).
        random: random sources (subset of the independent inputs, e.g. ``("Fz", "RRoc")``).
        marginals: input name -> uq.Beta (level applied).
        joint: JointDistribution of the random sources (the germ vector).
        mapping: InputMapping from germs to the dependent inputs (RRoc1H from the RRoc germ).
        model: ``"module:function"`` of the point model.
        backend: ``"fmu"`` or ``"python"``.
        profile, profile_seed: run-out shape mode (``"fixed"`` / ``"per_point"``) and seed.
        dependence: ``{"model": "comonotone"}`` (Sec. 7.3) or ``{"model": "gaussian_copula",
            "rank_correlation": rho_S}`` (module docstring).
        amplitude_law: amplitude law of the reconstructed run-out's orders 2..30
            (:data:`tire_fmu.physics.runout.AMPLITUDE_LAWS`; default ``"uniform"``, the reading of Sec. 7.3).
        height, curve_nodes: axle height by ``"curve"`` (interpolated) or ``"search"``; curve nodes.
        pcm_include_origin: PCM-Indep candidates include the germ mean (the UQ library's reading of
            Eq. 5.141, default) or only the roots of the (p+1)-order polynomials (Eq. 5.141 as printed, odd p).
    """

    spec: dict
    settings: dict
    run: dict
    entries: dict
    level: float
    random: tuple
    marginals: dict
    joint: uq.JointDistribution
    mapping: uq.InputMapping
    model: str
    backend: str
    profile: str
    profile_seed: int
    height: str
    curve_nodes: int
    model_options: dict = field(default_factory=dict)
    measurement: dict = field(default_factory=lambda: dict(MEASUREMENT))
    pcm_include_origin: bool = True
    amplitude_law: str = DEFAULT_AMPLITUDE_LAW
    dependence: dict = field(default_factory=lambda: {"model": "comonotone"})

    @property
    def sources(self) -> tuple:
        """Independent inputs (those without a ``source``), in Table 7.2 order."""
        return tuple(n for n in self.entries if not self.entries[n].get("source"))

    def physical_inputs(self, germ_points) -> tuple[np.ndarray, dict]:
        """Physical inputs at germ points, with the clipping of RRoc1H (module docstring, Sec. 7.3).

        Args:
            germ_points: array (n_points, n_random) in the germ space of :attr:`joint`.

        Returns:
            x: array (n_points, 3), columns F_z [N], RRoc [mm], RRoc1H [mm];
            info: ``{"rroc1h_clipped_to_zero": int, "rroc1h_clipped_to_rroc": int}``.
        """
        z = np.asarray(germ_points, dtype=float).reshape(-1, self.joint.n_dim)
        mapped = self.mapping.to_array(z)
        cols = []
        for name in INPUT_NAMES:
            if name in self.mapping.names:
                cols.append(mapped[:, self.mapping.names.index(name)])
            else:
                cols.append(np.full(z.shape[0], float(self.entries[name]["mean"])))
        x = np.column_stack(cols)
        neg = x[:, 2] < 0.0
        x[neg, 2] = 0.0
        high = x[:, 2] > x[:, 1]
        x[high, 2] = x[high, 1]
        return x, {"rroc1h_clipped_to_zero": int(neg.sum()), "rroc1h_clipped_to_rroc": int(high.sum())}

    def design(self, method: str, order: int, points: int | None, seed: int | None) -> np.ndarray:
        """Germ points of a design (Table 7.3): a method of :data:`SWEEP_METHODS`.

        Args:
            method: design method (registry name); ``mcs`` draws ``points`` germ samples like :func:`tire_fmu.uq.monte_carlo`.
            order: gPC total order p.
            points: number of points (lhs/random/mcs; None: 2 (N + 1) for lhs/random).
            seed: seed of lhs/random/mcs.

        Returns:
            array (n_points, n_random).
        """
        if method == MONTE_CARLO:
            if not points:
                raise ValueError("a Monte Carlo sweep needs --points")
            return self.joint.sample_germ(int(points), uq.as_generator(seed, what="Monte Carlo sweep"))
        extra = {"include_origin": self.pcm_include_origin} if method == "pcm-indep" else {}
        return uq.make_design(self.joint, order, method, points, seed, **extra).germ_points

    def curve_spec(self) -> dict:
        """Load range and node count of the deflection curve (the unscaled F_z support +- 2 % of the mean)."""
        b = beta_input(self.entries["Fz"], 1.0)
        pad = 0.02 * float(self.entries["Fz"]["mean"])
        return {"f_min_N": b.a - pad, "f_max_N": b.b + pad, "nodes": int(self.curve_nodes)}

    def key(self) -> dict:
        """Everything that determines a point's result (hashed into the results-file names)."""
        key = {"settings": self.settings, "run": self.run, "entries": self.entries, "level": self.level,
               "random": list(self.random), "model": self.model, "model_options": self.model_options,
               "backend": self.backend, "profile": self.profile, "profile_seed": self.profile_seed,
               "height": self.height, "curve": self.curve_spec() if self.height == "curve" else None,
               "amplitude_law": self.amplitude_law}
        if self.dependence["model"] != "comonotone":       # comonotone: the keys (and results files) of before
            key["dependence"] = self.dependence
        if not self.pcm_include_origin:
            key["pcm_include_origin"] = False
        return key

    def point_seed(self, index: int) -> int:
        """Run-out shape seed of point ``index`` (fixed mode: ``profile_seed``)."""
        if self.profile == "fixed":
            return int(self.profile_seed)
        return int(np.random.SeedSequence([int(self.profile_seed), int(index)]).generate_state(1)[0])

    def tasks(self, germ_points, curve: dict | None = None, fmu_path: str | None = None) -> tuple[list[dict], dict]:
        """Sweep tasks (one per point) for :func:`tire_fmu.simulation.executor.execute`.

        Args:
            germ_points: array (n_points, n_random).
            curve: deflection curve nodes ``{"F": [...], "z": [...]}`` (None: exact search per run).
            fmu_path: FMU to run (resolved once per sweep so that all points use the same build).

        Returns:
            (tasks, clipping info of :meth:`physical_inputs`).
        """
        z = np.asarray(germ_points, dtype=float).reshape(-1, self.joint.n_dim)
        x, info = self.physical_inputs(z)
        options = {"settings": self.settings, "run": self.run, "backend": self.backend, "fmu": fmu_path,
                   "curve": curve, "amplitude_law": self.amplitude_law, **self.model_options}
        tasks = []
        for i in range(z.shape[0]):
            inputs = {INPUT_KEYS[n]: float(x[i, j]) for j, n in enumerate(INPUT_NAMES)}
            inputs["profile_seed"] = self.point_seed(i)
            tasks.append({"index": i, "germ": [float(v) for v in z[i]], "inputs": inputs, "model": self.model,
                          "options": options})
        return tasks, info


def _law(name: str, unit: str) -> sc.Table:
    return sc.table(f"law of {name} (Table 7.2 row overrides)", {
        "mean": sc.number("mean", unit), "std": sc.number("standard deviation", unit, gt=0.0),
        "alpha": sc.number("beta-law shape alpha", "", gt=0.0), "beta": sc.number("beta-law shape beta", "", gt=0.0),
        "unit": sc.string("unit (for reports)"),
        "source": sc.string("the random source it follows (comonotone), e.g. RRoc"),
    })


_POINTS = sc.array(sc.integer("number of points", ge=1, le=10**6), "points of each design")

#: The scenario kind ``lsu_uq``: the LSU rig (:data:`tire_fmu.scenarios.lsu.TABLES`), ``[uq]`` and ``[study]``.
SCHEMA = sc.scenario("stochastic low-speed uniformity (Ch. 7)", {
    **LSU_TABLES,
    "uq": sc.table("the stochastic problem and the default sweep", {
        "method": sc.string("design method", "pcm-indep", choices=(*SWEEP_METHODS, *uq.METHOD_ALIASES)),
        "order": sc.integer("gPC total order p", 5, ge=1, le=12),
        "points": sc.integer("number of points (random / lhs / mcs)", ge=1, le=10**6),
        "seed": sc.integer("seed of lhs / random / mcs designs", 2024, ge=0),
        "random": sc.array(sc.string("random source", choices=("Fz", "RRoc")),
                           "random sources (default: all independent inputs)", min_items=1),
        "level": sc.number("fraction of the Table 7.2 ranges (Fig. 7.11)", "", 1.0, gt=0.0, le=1.0),
        "profile": sc.string("run-out shape: one realisation or one per point", "fixed", choices=("fixed", "per_point")),
        "profile_seed": sc.integer("seed of the harmonic-superposition shape", 7, ge=0),
        "amplitude_law": sc.string("amplitude law of the run-out's orders 2-30 (physics/runout.py)",
                                   DEFAULT_AMPLITUDE_LAW, choices=tuple(AMPLITUDE_LAWS)),
        "height": sc.string("axle height from the static deflection-force curve, or by search", "curve",
                            choices=("curve", "search")),
        "curve_nodes": sc.integer("static evaluations on the deflection-force curve", 40, ge=4, le=10000),
        "model": sc.string("point model: lsu, stand_in or module:function", "lsu"),
        "model_options": sc.table("options passed to the point model", {}, extra=sc.Key("any")),
        "backend": sc.string("backend of the point model", "fmu", choices=("fmu", "python")),
        "pcm_include_origin": sc.flag("PCM-Indep candidates: the roots plus the germ mean", True),
        "dependence": sc.table("dependence of RRoc1H on RRoc (issue 24; lsu_uq/dependence.py)", {
            "model": sc.string("comonotone (one germ, Sec. 7.3) or gaussian_copula (Nataf transform)", "comonotone",
                               choices=DEPENDENCE_MODELS),
            "rank_correlation": sc.number("Spearman rank correlation of RRoc and RRoc1H (gaussian_copula)", "",
                                          gt=-1.0, lt=1.0)},
            requires={"model": {"gaussian_copula": ("rank_correlation",)}}),
        "inputs": sc.table("Table 7.2 rows (overrides)", {"Fz": _law("F_z", "N"), "RRoc": _law("RRoc", "mm"),
                                                         "RRoc1H": _law("RRoc1H", "mm")}),
        "measurement": sc.table("the measured RFV statistics (Table 7.3)", {
            "RFV_mean_N": sc.number("measured mean RFV", "N", MEASUREMENT["RFV_mean_N"], gt=0.0),
            "RFV_std_N": sc.number("measured std of the RFV", "N", MEASUREMENT["RFV_std_N"], gt=0.0)}),
    }),
    "study": sc.table("the studies of `tire-fmu run`", {
        "run": sc.array(sc.string("study", choices=("sweep", "table7.3", "individual", "levels")),
                        "studies run by `tire-fmu run`", ["sweep"], min_items=1),
        "surrogate_samples": sc.integer("samples of each expansion for percentiles, PDFs and box plots", 20000,
                                        ge=100, le=10**7),
        "progress": sc.flag("progress bar", False),
        "table73": sc.table("Table 7.3 designs: points per method (default: the thesis's)", {
            **{m: _POINTS for m in (*uq.METHODS, *uq.METHOD_ALIASES)},
            MONTE_CARLO: sc.integer("Monte Carlo runs", ge=2, le=10**6)}),
        "individual": sc.table("Fig. 7.8: one source random, the others at their means", {
            "cases": sc.array(sc.array(sc.string("random source", choices=("Fz", "RRoc")), "", min_items=1),
                              "the cases", [["Fz"], ["RRoc"]], min_items=1)}),
        "levels": sc.table("Fig. 7.11: ranges scaled about the means, shapes kept", {
            "values": sc.array(sc.number("level", "", gt=0.0, le=1.0), "the levels", [1.0, 0.9, 0.8, 0.7, 0.6],
                               min_items=1)}),
    }),
})


def validated(spec: dict) -> dict:
    """A stochastic LSU scenario checked against :data:`SCHEMA`, with its defaults filled in."""
    return sc.validate(spec, SCHEMA)


def uq_table(spec: dict) -> dict:
    """The ``[uq]`` table of a scenario, validated (defaults filled in)."""
    return dict(validated(spec)["uq"])


def _entries(u: dict) -> dict:
    """Table 7.2 with the ``[uq.inputs]`` overrides."""
    entries = copy.deepcopy(TABLE_7_2)
    for name, row in u["inputs"].items():
        entries[name].update(row)
    return entries


def dependence_of(u: dict) -> dict:
    """The ``[uq.dependence]`` table as the problem's ``dependence`` (a missing correlation named)."""
    d = dict(u.get("dependence", {}))
    model = d.get("model", "comonotone")
    if model == "comonotone":
        return {"model": model}
    if "rank_correlation" not in d:
        raise ValueError("[uq.dependence] model = \"gaussian_copula\" needs rank_correlation (the Spearman "
                         "correlation of RRoc and RRoc1H, in (-1, 1))")
    return {"model": model, "rank_correlation": float(d["rank_correlation"])}


def _copula_joint(entries: dict, marginals: dict, random: tuple, dependence: dict) -> uq.NatafJoint:
    """The random inputs with their own germs, each dependent input joined to its source by the copula."""
    names = [n for n in entries if (entries[n].get("source") or n) in random]
    pairs = {(entries[n]["source"], n): dependence["rank_correlation"] for n in names if entries[n].get("source")}
    return uq.NatafJoint({n: marginals[n] for n in names}, pairs, measure="spearman")


def _germs(entries: dict, marginals: dict, random: Sequence[str], dependence: dict | None = None) -> tuple:
    """(random sources in table order, their joint law, the mapping of germs to the inputs they drive)."""
    sources = tuple(n for n in entries if not entries[n].get("source"))
    bad = [r for r in random if r not in sources]
    if bad or not random:
        raise ValueError(f"random sources {list(random)} must be a non-empty subset of {list(sources)}")
    random = tuple(n for n in sources if n in random)
    if dependence is not None and dependence["model"] == "gaussian_copula":
        joint = _copula_joint(entries, marginals, random, dependence)
        return random, joint, uq.InputMapping(joint)
    joint = uq.JointDistribution({n: marginals[n] for n in random})
    outputs = {}
    for n, e in entries.items():
        src = e.get("source")
        if src is None and n in random:
            outputs[n] = n
        elif src is not None and src in random:
            outputs[n] = (src, marginals[n])
    return random, joint, uq.InputMapping(joint, outputs)


def build_problem(spec: dict, *, level: float | None = None, random: Sequence[str] | None = None,
                  backend: str | None = None, dependence: str | None = None) -> LsuUqProblem:
    """Build the stochastic LSU problem of a scenario (kind ``lsu_uq``).

    Args:
        spec: scenario dict (``[rig]``, ``[analysis]``, ``[simulation]`` as for kind ``lsu``; ``[uq]``).
        level: variance level (default ``uq.level``, 1.0).
        random: random sources (default ``uq.random``, all independent inputs: F_z and RRoc).
        backend: ``"fmu"`` or ``"python"`` (default ``uq.backend``, fmu).
        dependence: a model of :data:`DEPENDENCE_MODELS` (default ``uq.dependence.model``, comonotone).

    Returns:
        LsuUqProblem.
    """
    from ...scenarios.lsu import lsu_settings

    spec = validated(spec)
    u = spec["uq"]
    entries = _entries(u)
    level = float(u["level"] if level is None else level)
    marginals = {n: beta_input(e, level) for n, e in entries.items()}
    sources = tuple(n for n in entries if not entries[n].get("source"))
    if dependence is not None:
        if dependence not in DEPENDENCE_MODELS:
            raise ValueError(f"dependence model {dependence!r} must be one of {', '.join(DEPENDENCE_MODELS)}")
        u = dict(u, dependence=dict(u.get("dependence", {}), model=dependence))
    dep = dependence_of(u)
    random, joint, mapping = _germs(entries, marginals, tuple(u.get("random", sources) if random is None else random),
                                    dep)
    settings, run = lsu_settings(spec)
    model = u["model"]
    return LsuUqProblem(spec=spec, settings=dict(settings, rro_profile=""), run=run, entries=entries, level=level,
                        random=random, marginals=marginals, joint=joint, mapping=mapping,
                        model=MODELS.get(model, model), backend=str(backend or u["backend"]),
                        profile=u["profile"], profile_seed=u["profile_seed"], height=u["height"],
                        curve_nodes=u["curve_nodes"], model_options=dict(u["model_options"]),
                        measurement=dict(u["measurement"]), pcm_include_origin=u["pcm_include_origin"],
                        amplitude_law=u["amplitude_law"], dependence=dep)
