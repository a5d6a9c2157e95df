"""Typed results of ``conformod.module`` / ``module_file``, built from the one JSON serializer of the library
(include/conformod/io/module_json.h), so ``ModuleResult.to_dict()`` is exactly what ``conformod module --json``
prints for the same mesh and request (only ``input.path`` is None for arrays and the timings differ).

Every nested object is a frozen dataclass (``Interval`` and the pairs are NamedTuples, so ``lo, hi = r.bounds``
still works). The nested objects also answer ``obj["json_name"]`` like the dicts of earlier versions did (with
their old keys, e.g. ``circle["radius_uncertainty"]``), and ``obj.to_dict()`` gives their JSON. A JSON field
that has no typed attribute yet (added to the serializer, not here) is still reachable as ``obj.name`` and in
``to_dict()``.
"""
from __future__ import annotations

import copy
import dataclasses
import json
from typing import Any, Callable, ClassVar, Dict, List, NamedTuple, Optional, Tuple, Union

import numpy as np

__all__ = [
    "Interval", "InputInfo", "Topology", "Loop", "RefinementStep", "Refinement", "FactorizationSolver",
    "CircleDomainSolver", "QuadrilateralEnergies", "QuadrilateralEnergyBounds", "AnnulusEnergies",
    "AnnulusEnergyBounds", "TorusEnergies", "Cut", "CircleUncertainty", "Circle", "ErrorEstimate",
    "HyperbolicMetric", "Flow", "TorusBox", "HomologyBasis", "OrientedTau", "TorusPeriods", "Torus", "Timings",
    "MatrixBox", "SpectrumValue", "PeriodHomologyBasis", "SchottkyDouble", "PeriodMatrix", "BoundaryGeodesic",
    "ModuleResult",
]


class Interval(NamedTuple):
    """A bracket [lo, hi]; its repr shows both ends at full precision."""
    lo: float
    hi: float

    @property
    def width(self) -> float:
        return self.hi - self.lo


def _interval(x: Optional[List[float]]) -> Optional[Interval]:
    return None if x is None else Interval(x[0], x[1])


@dataclasses.dataclass(frozen=True)
class _Record:
    """Base of the typed records (frozen dataclasses): dict-style access by JSON name, to_dict() / to_json(), and
    attribute access to JSON fields that have no typed attribute yet."""
    #: this object's JSON, kept for to_dict() (out of repr and comparisons)
    _json: Dict[str, Any] = dataclasses.field(default_factory=dict, repr=False, compare=False)
    #: JSON name -> attribute name (a keyword, or a name that is not an identifier).
    _renames: ClassVar[Dict[str, str]] = {}
    #: old dict keys of earlier versions -> how to get the value.
    _legacy: ClassVar[Dict[str, Callable[[Any], Any]]] = {}
    #: attribute -> how to build it from the JSON value (nested records).
    _build: ClassVar[Dict[str, Callable[[Any], Any]]] = {}

    @classmethod
    def from_dict(cls, d: Dict[str, Any], **extra: Any) -> Any:
        kwargs: Dict[str, Any] = {}
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            if f.name == "_json" or f.name in extra:
                continue
            key = next((k for k, a in cls._renames.items() if a == f.name), f.name)
            if key in d:
                value = d[key]
                kwargs[f.name] = cls._build[f.name](value) if f.name in cls._build and value is not None else value
        return cls(_json=d, **kwargs, **extra)  # type: ignore[call-arg]

    def to_dict(self) -> Dict[str, Any]:
        """This object's part of the CLI's JSON."""
        return copy.deepcopy(self._json)

    def to_json(self) -> str:
        return json.dumps(self._json)

    def __getitem__(self, key: str) -> Any:
        if key in self._legacy:
            return self._legacy[key](self)
        if key in self._json:
            name = self._renames.get(key, key)
            return getattr(self, name)
        raise KeyError(key)

    def get(self, key: str, default: Any = None) -> Any:
        try:
            return self[key]
        except KeyError:
            return default

    def __contains__(self, key: object) -> bool:
        return key in self._json or key in self._legacy

    def keys(self) -> List[str]:
        return list(self._json)

    def __getattr__(self, name: str) -> Any:  # only for names that are not attributes
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self.__dict__["_json"][name]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no attribute {name!r}") from None


def _list_of(build: Callable[[Any], Any]) -> Callable[[List[Any]], List[Any]]:
    return lambda xs: [build(x) for x in xs]


@dataclasses.dataclass(frozen=True)
class InputInfo(_Record):
    path: Optional[str] = None
    vertices: int = 0
    faces: int = 0
    mesh_vertices: int = 0
    mesh_triangles: int = 0


@dataclasses.dataclass(frozen=True)
class Topology(_Record):
    genus: int = 0
    boundary_loops: int = 0
    components: int = 0
    euler_characteristic: int = 0
    topology_class: str = ""  #: JSON "class": 'disk', 'annulus', 'multiply_connected', 'closed', 'unsupported'
    _renames: ClassVar[Dict[str, str]] = {"class": "topology_class"}


@dataclasses.dataclass(frozen=True)
class Loop(_Record):
    min_vertex: int = 0  #: smallest input vertex id on the loop (its stable name)
    vertices: int = 0
    length: float = 0.0


@dataclasses.dataclass(frozen=True)
class RefinementStep(_Record):
    vertices: int = 0
    dofs: int = 0
    relative_width: float = 0.0
    indicator: float = 0.0


@dataclasses.dataclass(frozen=True)
class Refinement(_Record):
    """Quadrilaterals and annuli: every field; tori: rounds, vertices, limited."""
    rounds: int = 0
    vertices: int = 0
    limited: bool = False
    triangles: Optional[int] = None
    order: Optional[int] = None
    dofs: Optional[int] = None
    strategy: Optional[str] = None
    tolerance: Optional[float] = None
    relative_width: Optional[float] = None
    reached: Optional[bool] = None
    history: List[RefinementStep] = dataclasses.field(default_factory=list)
    missed_by: Optional[float] = None
    _build: ClassVar[Dict[str, Callable[[Any], Any]]] = {"history": _list_of(RefinementStep.from_dict)}


@dataclasses.dataclass(frozen=True)
class FactorizationSolver(_Record):
    """Quadrilaterals, annuli, tori: CHOLMOD timings and counts."""
    analyze_s: float = 0.0
    factor_s: float = 0.0
    solve_s: float = 0.0
    factorizations: int = 0
    inlined_openmp_regions: int = 0


@dataclasses.dataclass(frozen=True)
class CircleDomainSolver(_Record):
    """Circle domains. The last three are not in the JSON's "solver" (they are the result's flipped_triangles and
    flow.newton_steps / flow.final_curvature_error); kept for callers of earlier versions."""
    symbolic_analyses: int = 0
    flipped_triangles: int = 0
    newton_steps: int = 0
    final_curvature_error: float = 0.0
    _legacy: ClassVar[Dict[str, Callable[[Any], Any]]] = {
        "flipped_triangles": lambda s: s.flipped_triangles, "newton_steps": lambda s: s.newton_steps,
        "final_curvature_error": lambda s: s.final_curvature_error}


@dataclasses.dataclass(frozen=True)
class QuadrilateralEnergies(_Record):
    f1: float = 0.0
    f2: float = 0.0


@dataclasses.dataclass(frozen=True)
class QuadrilateralEnergyBounds(_Record):
    f1: Interval = Interval(0.0, 0.0)
    f2: Interval = Interval(0.0, 0.0)
    _build: ClassVar[Dict[str, Callable[[Any], Any]]] = {"f1": _interval, "f2": _interval}


@dataclasses.dataclass(frozen=True)
class AnnulusEnergies(_Record):
    f: float = 0.0
    g: float = 0.0


@dataclasses.dataclass(frozen=True)
class AnnulusEnergyBounds(_Record):
    f: Interval = Interval(0.0, 0.0)
    g: Interval = Interval(0.0, 0.0)
    _build: ClassVar[Dict[str, Callable[[Any], Any]]] = {"f": _interval, "g": _interval}


@dataclasses.dataclass(frozen=True)
class TorusEnergies(_Record):
    """Dirichlet energies of the harmonic one-forms of the classes (0,1), (1,0), (1,1), (1,-1)."""
    e_0_1: float = 0.0
    e_1_0: float = 0.0
    e_1_1: float = 0.0
    e_1_m1: float = 0.0
    _renames: ClassVar[Dict[str, str]] = {"0,1": "e_0_1", "1,0": "e_1_0", "1,1": "e_1_1", "1,-1": "e_1_m1"}


@dataclasses.dataclass(frozen=True)
class Cut(_Record):
    """Annuli: the cut path from the outer to the inner loop (-1: a vertex added by refinement)."""
    vertices: int = 0
    start_vertex: int = 0
    end_vertex: int = 0


@dataclasses.dataclass(frozen=True)
class CircleUncertainty(_Record):
    center: Tuple[Optional[float], Optional[float]] = (None, None)
    radius: Optional[float] = None
    _build: ClassVar[Dict[str, Callable[[Any], Any]]] = {"center": tuple}


@dataclasses.dataclass(frozen=True)
class Circle(_Record):
    loop: Loop = Loop()
    role: str = ""  #: 'outer', 'concentric', 'axis' or 'free'
    center: Tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0
    roundness: float = 0.0
    uncertainty: CircleUncertainty = CircleUncertainty()
    hyperbolic_length: Optional[float] = None
    hyperbolic_length_uncertainty: Optional[float] = None
    _build: ClassVar[Dict[str, Callable[[Any], Any]]] = {
        "loop": Loop.from_dict, "center": tuple, "uncertainty": CircleUncertainty.from_dict}
    _legacy: ClassVar[Dict[str, Callable[[Any], Any]]] = {
        "min_vertex": lambda c: c.loop.min_vertex, "vertices": lambda c: c.loop.vertices,
        "length": lambda c: c.loop.length, "center_uncertainty": lambda c: c.uncertainty.center,
        "radius_uncertainty": lambda c: c.uncertainty.radius}

    @property
    def min_vertex(self) -> int:
        return self.loop.min_vertex


@dataclasses.dataclass(frozen=True)
class ErrorEstimate(_Record):
    method: str = ""
    reported: str = ""
    order: float = 0.0
    safety: float = 0.0
    fine_vertices: int = 0
    fine_newton_steps: int = 0
    seconds: float = 0.0


@dataclasses.dataclass(frozen=True)
class HyperbolicMetric(_Record):
    area: float = 0.0
    newton_steps: int = 0
    final_angle_error: float = 0.0
    degenerate_triangles: int = 0
    seconds: float = 0.0
    error_estimate: bool = False
    tie_tolerance: Optional[float] = None


@dataclasses.dataclass(frozen=True)
class Flow(_Record):
    newton_steps: int = 0
    flips: int = 0
    final_curvature_error: float = 0.0
    max_gauss_bonnet_error: float = 0.0
    seconds: float = 0.0
    step_seconds: List[float] = dataclasses.field(default_factory=list)


class TorusBox(NamedTuple):
    """The rigorous enclosure box of tau: (re, im) brackets."""
    re: Interval
    im: Interval


def _box(d: Dict[str, List[float]]) -> TorusBox:
    return TorusBox(Interval(*d["re"]), Interval(*d["im"]))


class HomologyBasis(NamedTuple):
    """The two loops a, b of the homology basis, as input vertex ids."""
    a: List[int]
    b: List[int]


@dataclasses.dataclass(frozen=True)
class OrientedTau(_Record):
    """tau without identifying mirror images (-1/2 <= Re tau < 1/2)."""
    tau: complex = 0j
    box: TorusBox = TorusBox(Interval(0.0, 0.0), Interval(0.0, 0.0))
    convention: str = ""

    @classmethod
    def from_dict(cls, d: Dict[str, Any], **extra: Any) -> Any:
        return super().from_dict(d, tau=complex(d["re"], d["im"]), box=_box(d["box"]))


@dataclasses.dataclass(frozen=True)
class TorusPeriods(_Record):
    a: complex = 1 + 0j
    b: complex = 0j
    _build: ClassVar[Dict[str, Callable[[Any], Any]]] = {"a": lambda p: complex(*p), "b": lambda p: complex(*p)}


@dataclasses.dataclass(frozen=True)
class Torus(_Record):
    """Closed genus-1 surfaces (torus.h conventions). JSON: the result's "tau" object."""
    tau: complex = 0j  #: 0 <= Re tau <= 1/2, |tau| >= 1 (mirror images identified)
    box: TorusBox = TorusBox(Interval(0.0, 0.0), Interval(0.0, 0.0))
    convention: str = ""
    oriented: OrientedTau = OrientedTau()
    unreduced: complex = 0j
    periods: TorusPeriods = TorusPeriods()
    reduction: List[int] = dataclasses.field(default_factory=list)
    homology_basis: HomologyBasis = HomologyBasis([], [])
    energies: TorusEnergies = TorusEnergies()
    _build: ClassVar[Dict[str, Callable[[Any], Any]]] = {
        "box": _box, "oriented": OrientedTau.from_dict, "unreduced": lambda u: complex(u["re"], u["im"]),
        "periods": TorusPeriods.from_dict, "homology_basis": lambda h: HomologyBasis(h["a"], h["b"]),
        "energies": TorusEnergies.from_dict}
    _legacy: ClassVar[Dict[str, Callable[[Any], Any]]] = {
        "tau": lambda t: t.tau, "tau_oriented": lambda t: t.oriented.tau, "tau_unreduced": lambda t: t.unreduced}

    @classmethod
    def from_dict(cls, d: Dict[str, Any], **extra: Any) -> Any:
        return super().from_dict(d, tau=complex(d["re"], d["im"]))


class MatrixBox(NamedTuple):
    """Entrywise enclosure of a complex matrix: re = (lo, hi), im = (lo, hi), each a real (g, g) array."""
    re: Tuple[Any, Any]
    im: Tuple[Any, Any]


def _real(rows: List[List[float]]) -> Any:
    return np.array(rows, dtype=float).reshape(len(rows), -1)


def _complex(d: Dict[str, List[List[float]]]) -> Any:
    return _real(d["re"]) + 1j * _real(d["im"])


def _matrix_box(d: Dict[str, Dict[str, List[List[float]]]]) -> MatrixBox:
    return MatrixBox((_real(d["re"]["lo"]), _real(d["re"]["hi"])), (_real(d["im"]["lo"]), _real(d["im"]["hi"])))


class SpectrumValue(NamedTuple):
    """One energy of the spectrum, its rigorous bracket and the integer periods (p, q) attaining it."""
    energy: float
    bounds: Interval
    periods: Any  #: int array of length 2g, in the unreduced canonical basis


class PeriodHomologyBasis(NamedTuple):
    """The tree-cotree loops (input vertex ids; empty for a double) and the canonical cycles a_1..a_g, b_1..b_g as
    integer combinations of them (rows of an int array)."""
    loops: List[List[int]]
    cycles: Any


@dataclasses.dataclass(frozen=True)
class SchottkyDouble(_Record):
    """The Schottky double of a bordered surface: its genus 2g + loops - 1, the surface's loops and genus."""
    genus: int = 0
    loops: int = 0
    surface_genus: int = 0
    split_edges: int = 0


@dataclasses.dataclass(frozen=True, eq=False)
class PeriodMatrix(_Record):
    """Closed genus >= 2 and bordered surfaces (docs/period-matrices.md). NumPy arrays: omega, reduced (complex g by
    g), transform (int 2g by 2g, reduced = transform . omega), gram_upper / gram_lower (the rigorous Gram bounds Q_h
    >= Q >= Q*, ordering (a, b)); spectrum / spectrum_bounds the energy spectrum (8 energies, (8, 2) brackets).
    JSON: the result's "period_matrix" object, with "energy_spectrum", "double" and "class_key" beside it."""
    genus: int = 0  #: of the closed surface computed (the double's for a bordered input)
    omega: Any = None  #: unreduced Omega in the canonical basis
    box: Optional[MatrixBox] = None  #: enclosure of omega
    reduced: Any = None  #: Siegel-reduced Omega
    reduced_box: Optional[MatrixBox] = None
    transform: Any = None
    gram_upper: Any = None
    gram_lower: Any = None
    asymmetry: float = 0.0
    estimate: str = ""
    convention: str = ""
    homology_basis: PeriodHomologyBasis = PeriodHomologyBasis([], None)
    vertices: int = 0
    spectrum: Any = None  #: the energies, increasing (float array)
    spectrum_bounds: Any = None  #: (n, 2) float array of their brackets
    energy_spectrum: List[SpectrumValue] = dataclasses.field(default_factory=list)
    double: Optional[SchottkyDouble] = None  #: None for a closed surface
    class_key: str = ""  #: 'genus2/0', 'genus1/1', ... of the input surface
    #: bordered surfaces: the energies of the double's forms with zero periods on the reflection-invariant cycles
    reflection_spectrum: List[SpectrumValue] = dataclasses.field(default_factory=list)
    #: bordered surfaces: the canonical reflection-adapted Omega H'/2 + iT' (complex), else None
    canonical_reflection_form: Any = None
    _build: ClassVar[Dict[str, Callable[[Any], Any]]] = {
        "box": _matrix_box, "transform": lambda m: np.array(m, dtype=int),
        "homology_basis": lambda h: PeriodHomologyBasis(h["loops"], np.array(h["cycles"], dtype=int))}

    @classmethod
    def from_module_json(cls, j: Dict[str, Any]) -> "PeriodMatrix":
        pm = j["period_matrix"]

        def values(entries):
            return [SpectrumValue(e["energy"], Interval(*e["bounds"]), np.array(e["periods"], dtype=int))
                    for e in entries]
        spectrum = values(j["energy_spectrum"])
        adapted = pm.get("reflection_adapted")
        red = pm["reduced"]
        return super().from_dict(
            pm, omega=_complex(pm), reduced=_complex(red), reduced_box=_matrix_box(red["box"]),
            gram_upper=_real(pm["gram"]["upper"]), gram_lower=_real(pm["gram"]["lower"]),
            spectrum=np.array([v.energy for v in spectrum]),
            spectrum_bounds=np.array([tuple(v.bounds) for v in spectrum], dtype=float).reshape(-1, 2),
            energy_spectrum=spectrum,
            double=SchottkyDouble.from_dict(j["double"]) if j.get("double") is not None else None,
            class_key=j["class_key"],
            reflection_spectrum=values(adapted["spectrum"]) if adapted else [],
            canonical_reflection_form=_complex(adapted["canonical"]) if adapted else None)


@dataclasses.dataclass(frozen=True)
class BoundaryGeodesic(_Record):
    """A bordered surface's boundary loop as a geodesic of its hyperbolic metric (module(..., hyperbolic_lengths=
    True); docs/bordered-hyperbolic.md): the loop's position in `loops`, its smallest input vertex id, vertex count,
    length and validated uncertainty (below_validated_size: a loop under the validated vertex count, widened)."""
    loop: int = 0
    min_vertex: int = 0
    vertices: int = 0
    length: float = 0.0
    uncertainty: Optional[float] = None
    below_validated_size: bool = False


@dataclasses.dataclass(frozen=True)
class Timings(_Record):
    """Seconds: reading the file, cleaning, the solve, writing outputs (0 in Python), the whole call."""
    read: float = 0.0
    clean: float = 0.0
    solve: float = 0.0
    write: float = 0.0
    total: float = 0.0


Energies = Union[QuadrilateralEnergies, AnnulusEnergies, TorusEnergies]
EnergyBounds = Union[QuadrilateralEnergyBounds, AnnulusEnergyBounds]
Solver = Union[FactorizationSolver, CircleDomainSolver]


@dataclasses.dataclass(frozen=True, eq=False, repr=False)
class ModuleResult:
    """The conformal invariants of one surface. Fields the class does not have are None (or empty lists)."""
    kind: str  #: 'quadrilateral', 'annulus', 'circle_domain', 'torus' or 'period_matrix' (JSON "method")
    module: float  #: quadrilateral h, annulus r, circle domain r1, torus Im tau, period matrix: smallest energy
    bounds: Optional[Interval]  #: rigorous for the piecewise-linear surface; None for circle domains
    invariants: List[float]  #: [h], [r], [r1, c2, r2, c3x, c3y, r3, ...] or [Re tau, Im tau]
    #: circle domains: estimated error of each invariant (Richardson, mesh vs interpolatory subdivision); None without
    #: the estimate and for the bracketed kinds (see bounds)
    uncertainty: Optional[List[Optional[float]]]
    corners: Optional[List[int]]  #: quadrilateral corners p1..p4 (input ids)
    topology: Topology
    loops: List[Loop]  #: boundary loops by decreasing 3D length
    circles: List[Circle]  #: circle domains: one per loop
    torus: Optional[Torus]
    period_matrix: Optional[PeriodMatrix]  #: closed genus >= 2, bordered genus >= 1 (and method 'double')
    #: annulus: core geodesic length 2 pi^2 / ln(1/r) and its bracket (from r's); circle domains: per circle
    hyperbolic_length: Optional[float]
    hyperbolic_length_bounds: Optional[Interval]
    energies: Optional[Energies]  #: Dirichlet energies of the harmonic functions (None for circle domains)
    energy_bounds: Optional[EnergyBounds]
    refinement: Optional[Refinement]
    solver: Solver
    warnings: List[str]
    input: InputInfo
    timings: Timings  #: JSON "timings_s"
    outer_loop: Optional[Loop]  #: annuli
    cut: Optional[Cut]  #: annuli
    error_estimate: Optional[ErrorEstimate]  #: circle domains with the estimate
    hyperbolic: Optional[HyperbolicMetric]  #: circle domains
    #: bordered surfaces of genus >= 1 with hyperbolic_lengths=True: one per loop, in `loops` order; else None
    hyperbolic_lengths: Optional[List[BoundaryGeodesic]]
    flow: Optional[Flow]  #: circle domains
    flipped_triangles: Optional[int]  #: circle domains: input faces the map flips
    map_flipped_triangles: Optional[int]  #: circle domains: map faces flipped
    uv: Any  #: (n_input, 2) image of each input vertex; NaN for dropped vertices
    map_vertices: Any  #: the mesh the map lives on (refined if asked)
    map_faces: Any  #: its triangles (circle domains: the flow's intrinsic Delaunay faces, JSON "map_faces")
    map_uv: Any
    descriptor: Any  #: the shape Descriptor (conformod.describe); None if the invariants are not finite
    _json: Dict[str, Any] = dataclasses.field(repr=False)

    @classmethod
    def _from_compiled(cls, text: str, uv: Any, map_vertices: Any, map_faces: Any, map_uv: Any,
                       descriptor: Any) -> "ModuleResult":
        j = json.loads(text)
        kind = j["method"]
        opt = lambda key, build: build(j[key]) if j.get(key) is not None else None  # noqa: E731
        energies: Optional[Energies] = None
        energy_bounds: Optional[EnergyBounds] = None
        if kind == "quadrilateral":
            energies = QuadrilateralEnergies.from_dict(j["energies"])
            energy_bounds = QuadrilateralEnergyBounds.from_dict(j["energy_bounds"])
        elif kind == "annulus":
            energies = AnnulusEnergies.from_dict(j["energies"])
            energy_bounds = AnnulusEnergyBounds.from_dict(j["energy_bounds"])
        torus = opt("tau", Torus.from_dict)
        if torus is not None:
            energies = torus.energies
        if kind == "circle_domain":
            solver: Solver = CircleDomainSolver.from_dict(
                j["solver"], flipped_triangles=j["flipped_triangles"], newton_steps=j["flow"]["newton_steps"],
                final_curvature_error=j["flow"]["final_curvature_error"])
        else:
            solver = FactorizationSolver.from_dict(j["solver"])
        return cls(
            kind=kind, module=j["module"], bounds=_interval(j["bounds"]), invariants=j["invariants"],
            uncertainty=j["uncertainty"] if j.get("error_estimate") is not None else None,
            corners=j.get("corners"), topology=Topology.from_dict(j["topology"]),
            loops=[Loop.from_dict(x) for x in j["loops"]],
            circles=[Circle.from_dict(x) for x in j.get("circles", [])], torus=torus,
            period_matrix=PeriodMatrix.from_module_json(j) if kind == "period_matrix" else None,
            hyperbolic_length=j.get("hyperbolic_length"),
            hyperbolic_length_bounds=_interval(j.get("hyperbolic_length_bounds")), energies=energies,
            energy_bounds=energy_bounds, refinement=opt("refinement", Refinement.from_dict), solver=solver,
            warnings=j["warnings"], input=InputInfo.from_dict(j["input"]), timings=Timings.from_dict(j["timings_s"]),
            outer_loop=opt("outer_loop", Loop.from_dict), cut=opt("cut", Cut.from_dict),
            error_estimate=opt("error_estimate", ErrorEstimate.from_dict),
            hyperbolic=opt("hyperbolic", HyperbolicMetric.from_dict),
            hyperbolic_lengths=opt("hyperbolic_lengths", lambda ls: [BoundaryGeodesic.from_dict(x) for x in ls]),
            flow=opt("flow", Flow.from_dict),
            flipped_triangles=j.get("flipped_triangles"), map_flipped_triangles=j.get("map_flipped_triangles"),
            uv=uv, map_vertices=map_vertices, map_faces=map_faces, map_uv=map_uv, descriptor=descriptor, _json=j)

    def to_dict(self) -> Dict[str, Any]:
        """Exactly the JSON of `conformod module --json` (input.path None for arrays; timings differ)."""
        return copy.deepcopy(self._json)

    def to_json(self) -> str:
        return json.dumps(self._json)

    def __getattr__(self, name: str) -> Any:  # a JSON field without a typed attribute yet
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self.__dict__["_json"][name]
        except KeyError:
            raise AttributeError(f"ModuleResult has no attribute {name!r}") from None

    def __repr__(self) -> str:
        s = f"<conformod.ModuleResult {self.kind} module={self.module!r}"
        if self.torus is not None:
            s += f" tau={self.torus.tau!r} box={tuple(self.torus.box)!r}"
        elif self.period_matrix is not None:
            s += f" {self.period_matrix.class_key} spectrum={self.invariants!r}"
        elif self.bounds is not None:
            s += f" bounds=[{self.bounds.lo!r}, {self.bounds.hi!r}]"
        elif self.uncertainty is not None:
            s += f" invariants={self.invariants!r} uncertainty={self.uncertainty!r}"
        else:
            s += f" invariants={self.invariants!r}"
        return s + ">"
