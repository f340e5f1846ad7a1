"""SSP 1.0 packages: write and read ``SystemStructure.ssd`` (Modelica Association, "System Structure and
Parameterization", version 1.0, 2019).

What is used of the standard: one ``ssd:System`` whose ``ssd:Elements`` are ``ssd:Component`` elements (``source``
a path inside the package, ``type="application/x-fmu-sharedlibrary"``) with their ``ssd:Connectors`` (``kind``
input/output/parameter and an ``ssc:Real``/``ssc:String`` type element) and inline parameter bindings
(``ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet``, SSP 1.0 Sec. 5.6.4 and
ssv Sec. 7), the ``ssd:Connections`` between connectors (Sec. 5.3.3), and ``ssd:DefaultExperiment``. A package is a
folder (or its zip, ``.ssp``) with ``SystemStructure.ssd`` and the FMUs under ``resources/``.

A system with a communication step also carries, in its default experiment, the Open Simulation Platform's
algorithm annotation (SSP 1.0 Sec. 5.5 ``ssd:Annotations``, type ``com.opensimulationplatform``; OSP's "SSP
extensions" and libcosim's ``src/cosim/ssp/ssp_parser.cpp``): ``osp:FixedStepAlgorithm`` with ``baseStepSize`` and
``numWorkerThreads``.  Other tools skip an annotation whose type they do not know (SSP 1.0 Sec. 5.5), so the package
stays a plain SSP 1.0 system for them.  Why the thread count is written, and why 0 (issue 23): libcosim steps a
fixed-step execution's FMUs in a pool of ``numWorkerThreads`` threads, by default hardware_concurrency - 1, and its
pool runs a task in the submitting thread when it has no thread (``src/cosim/utility/thread_pool.hpp``,
``submit``).  FMUs that run Python take turns on the interpreter's lock anyway, so a pool buys them no parallelism,
and handing every call between the master's thread and a worker costs more than the call: measured on the
vehicle, 5 FMUs at 1 ms on 2 cores, a real-time factor of 0.61 with 0 worker threads against 1.0 with one
(``tire-fmu bench --only vehicle_rtf``).
"""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}
SSD_NAME = "SystemStructure.ssd"
FMU_TYPE = "application/x-fmu-sharedlibrary"
#: the name of every component's inline parameter set: Ecos applies the bindings of the set named in
#: ``init(parameter_set=...)`` (one name for all components = one initialisation), libcosim applies them all
PARAMETER_SET = "initial_values"
#: the ssc:Annotation type of the Open Simulation Platform's algorithm annotation (libcosim reads it)
OSP_ANNOTATION = "com.opensimulationplatform"
#: libcosim's worker threads for the package's fixed-step algorithm: none, the FMUs step in the master's thread (module
#: docstring)
OSP_WORKER_THREADS = 0


class SspError(ValueError):
    """A package that cannot be read: names the file and the element."""


@dataclass
class Component:
    """One FMU of the system: its name, its path inside the package, its parameters (name -> value) and connectors
    (name -> kind)."""

    name: str
    source: str
    parameters: dict[str, Any] = field(default_factory=dict)
    connectors: dict[str, str] = field(default_factory=dict)


@dataclass
class System:
    """A system structure: components in document order, connections (start element, start connector, end element,
    end connector), the default experiment (start, stop) [s], the package root; the communication step [s] and
    libcosim's worker threads of the OSP algorithm annotation (module docstring; None: no annotation)."""

    name: str
    components: list[Component]
    connections: list[tuple[str, str, str, str]]
    start_time: float = 0.0
    stop_time: float = 1.0
    root: Path = Path(".")
    step_size: float | None = None
    worker_threads: int | None = None


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _value_element(parent: ET.Element, value: Any) -> None:
    if isinstance(value, str):
        ET.SubElement(parent, _q("ssv", "String"), value=value)
    elif isinstance(value, bool) or isinstance(value, int) and not isinstance(value, float):
        ET.SubElement(parent, _q("ssv", "Integer"), value=str(int(value)))
    else:
        ET.SubElement(parent, _q("ssv", "Real"), value=repr(float(value)))


def _component_element(elements: ET.Element, comp: Component) -> None:
    el = ET.SubElement(elements, _q("ssd", "Component"), name=comp.name, source=comp.source, type=FMU_TYPE)
    connectors = ET.SubElement(el, _q("ssd", "Connectors"))
    for name, kind in comp.connectors.items():
        con = ET.SubElement(connectors, _q("ssd", "Connector"), name=name, kind=kind)
        ET.SubElement(con, _q("ssc", "String" if isinstance(comp.parameters.get(name), str) else "Real"))
    if comp.parameters:
        values = ET.SubElement(ET.SubElement(ET.SubElement(el, _q("ssd", "ParameterBindings")),
                                             _q("ssd", "ParameterBinding")), _q("ssd", "ParameterValues"))
        pset = ET.SubElement(values, _q("ssv", "ParameterSet"), version="1.0", name=PARAMETER_SET)
        params = ET.SubElement(pset, _q("ssv", "Parameters"))
        for name, value in comp.parameters.items():
            _value_element(ET.SubElement(params, _q("ssv", "Parameter"), name=name), value)


def write_package(folder: str | Path, system: System, fmus: Mapping[str, str | Path], zip_it: bool = True) -> Path:
    """Write the package folder (``SystemStructure.ssd``, ``resources/<fmu>``) and, with ``zip_it``, its ``.ssp`` zip
    beside it; returns the ``.ssd`` path.

    Args:
        folder: the package folder (created; an old one is replaced).
        system: the structure; each component's ``source`` is ``resources/<file name>``.
        fmus: file name -> path of the FMU to copy into ``resources/``.
    """
    for prefix, uri in NS.items():
        ET.register_namespace(prefix, uri)
    folder = Path(folder)
    if folder.exists():
        shutil.rmtree(folder)
    (folder / "resources").mkdir(parents=True)
    for name, path in fmus.items():
        shutil.copyfile(path, folder / "resources" / name)
    root = ET.Element(_q("ssd", "SystemStructureDescription"), version="1.0", name=system.name)
    sysel = ET.SubElement(root, _q("ssd", "System"), name=system.name)
    elements = ET.SubElement(sysel, _q("ssd", "Elements"))
    for comp in system.components:
        _component_element(elements, comp)
    connections = ET.SubElement(sysel, _q("ssd", "Connections"))
    for a, ac, b, bc in system.connections:
        ET.SubElement(connections, _q("ssd", "Connection"), startElement=a, startConnector=ac, endElement=b,
                      endConnector=bc)
    experiment = ET.SubElement(root, _q("ssd", "DefaultExperiment"), startTime=repr(system.start_time),
                               stopTime=repr(system.stop_time))
    if system.step_size is not None:
        _algorithm_annotation(experiment, system)
    ET.indent(root)
    ssd = folder / SSD_NAME
    ssd.write_bytes(ET.tostring(root, encoding="UTF-8", xml_declaration=True))
    if zip_it:
        with zipfile.ZipFile(folder.with_suffix(".ssp"), "w", zipfile.ZIP_DEFLATED) as zf:
            for path in sorted(folder.rglob("*")):
                if path.is_file():
                    zf.write(path, path.relative_to(folder).as_posix())
    return ssd


def _algorithm_annotation(experiment: ET.Element, system: System) -> None:
    """The OSP fixed-step algorithm annotation of the default experiment (module docstring)."""
    annotation = ET.SubElement(ET.SubElement(experiment, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                               type=OSP_ANNOTATION)
    threads = OSP_WORKER_THREADS if system.worker_threads is None else system.worker_threads
    ET.SubElement(ET.SubElement(annotation, _q("osp", "Algorithm")), _q("osp", "FixedStepAlgorithm"),
                  baseStepSize=repr(float(system.step_size)), numWorkerThreads=str(int(threads)))


def _read_algorithm(experiment: ET.Element | None, where: str) -> tuple[float | None, int | None]:
    """(baseStepSize [s], numWorkerThreads) of the OSP algorithm annotation, or (None, None) without one."""
    if experiment is None:
        return None, None
    for annotation in experiment.findall("ssd:Annotations/ssc:Annotation", NS):
        if annotation.get("type") != OSP_ANNOTATION:
            continue
        algorithm = annotation.find("osp:Algorithm/osp:FixedStepAlgorithm", NS)
        if algorithm is None:
            continue
        try:
            step = float(algorithm.get("baseStepSize"))
            threads = algorithm.get("numWorkerThreads")
            return step, None if threads is None else int(threads)
        except (TypeError, ValueError):
            raise SspError(f"{where}: osp:FixedStepAlgorithm needs a number baseStepSize and an integer "
                           f"numWorkerThreads, not {dict(algorithm.attrib)}") from None
    return None, None


def _parameter_value(param: ET.Element, where: str) -> Any:
    for tag, conv in (("Real", float), ("Integer", int), ("Boolean", lambda s: s == "true"), ("String", str)):
        el = param.find(f"ssv:{tag}", NS)
        if el is not None:
            return conv(el.get("value"))
    raise SspError(f"{where}: parameter {param.get('name')!r} has no ssv:Real/Integer/Boolean/String value")


def _read_component(el: ET.Element, where: str) -> Component:
    comp = Component(el.get("name"), el.get("source"))
    if not comp.name or not comp.source:
        raise SspError(f"{where}: an ssd:Component needs 'name' and 'source'")
    for con in el.findall("ssd:Connectors/ssd:Connector", NS):
        comp.connectors[con.get("name")] = con.get("kind")
    for param in el.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/"
                            "ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
        comp.parameters[param.get("name")] = _parameter_value(param, f"{where}, component {comp.name!r}")
    return comp


def read_package(path: str | Path) -> System:
    """Read a package folder or its ``SystemStructure.ssd`` (inline parameter bindings; see the module docstring).

    Raises:
        SspError: no ``.ssd``, no ``ssd:System``, a connection naming an unknown component or connector.
    """
    path = Path(path)
    ssd = path / SSD_NAME if path.is_dir() else path
    if not ssd.is_file():
        raise SspError(f"{ssd}: no such SSP system structure file")
    root = ET.parse(ssd).getroot()
    sysel = root.find("ssd:System", NS)
    if sysel is None:
        raise SspError(f"{ssd}: no ssd:System element")
    comps = [_read_component(el, str(ssd)) for el in sysel.findall("ssd:Elements/ssd:Component", NS)]
    by_name = {c.name: c for c in comps}
    connections = []
    for el in sysel.findall("ssd:Connections/ssd:Connection", NS):
        conn = (el.get("startElement"), el.get("startConnector"), el.get("endElement"), el.get("endConnector"))
        for comp, con in (conn[:2], conn[2:]):
            if comp not in by_name or con not in by_name[comp].connectors:
                raise SspError(f"{ssd}: connection {conn} names {comp}.{con}, which is not a declared connector")
        connections.append(conn)
    exp = root.find("ssd:DefaultExperiment", NS)
    start = float(exp.get("startTime", 0.0)) if exp is not None else 0.0
    stop = float(exp.get("stopTime", 1.0)) if exp is not None else 1.0
    step, threads = _read_algorithm(exp, str(ssd))
    return System(sysel.get("name") or root.get("name", ""), comps, connections, start, stop, ssd.parent, step,
                  threads)


def connector_names(names: Sequence[str], kind: str) -> dict[str, str]:
    """name -> kind for a list of connector names of one kind."""
    return {name: kind for name in names}
