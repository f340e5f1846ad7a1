"""SSP 1.0 packages: write and read ``SystemStructure.ssd`` (Modelica Association, "System Structure and
Parameterization", version 1.0, 2019).

What is used of the standard: one ``ssd:System`` whose ``ssd:Elements`` are ``ssd:Component`` elements (``source``
a path inside the package, ``type="application/x-fmu-sharedlibrary"``) with their ``ssd:Connectors`` (``kind``
input/output/parameter and an ``ssc:Real``/``ssc:String`` type element) and inline parameter bindings
(``ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet``, SSP 1.0 Sec. 5.6.4 and
ssv Sec. 7), the ``ssd:Connections`` between connectors (Sec. 5.3.3), and ``ssd:DefaultExperiment``. A package is a
folder (or its zip, ``.ssp``) with ``SystemStructure.ssd`` and the FMUs under ``resources/``.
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
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
SSD_NAME = "SystemStructure.ssd"
FMU_TYPE = "application/x-fmu-sharedlibrary"
#: the name of every component's inline parameter set: Ecos applies the bindings of the set named in
#: ``init(parameter_set=...)`` (one name for all components = one initialisation), libcosim applies them all
PARAMETER_SET = "initial_values"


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
    end connector), the default experiment (start, stop) [s], the package root."""

    name: str
    components: list[Component]
    connections: list[tuple[str, str, str, str]]
    start_time: float = 0.0
    stop_time: float = 1.0
    root: Path = Path(".")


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
    ET.SubElement(root, _q("ssd", "DefaultExperiment"), startTime=repr(system.start_time),
                  stopTime=repr(system.stop_time))
    ET.indent(root)
    ssd = folder / SSD_NAME
    ssd.write_bytes(ET.tostring(root, encoding="UTF-8", xml_declaration=True))
    if zip_it:
        with zipfile.ZipFile(folder.with_suffix(".ssp"), "w", zipfile.ZIP_DEFLATED) as zf:
            for path in sorted(folder.rglob("*")):
                if path.is_file():
                    zf.write(path, path.relative_to(folder).as_posix())
    return ssd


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
    return System(sysel.get("name") or root.get("name", ""), comps, connections, start, stop, ssd.parent)


def connector_names(names: Sequence[str], kind: str) -> dict[str, str]:
    """name -> kind for a list of connector names of one kind."""
    return {name: kind for name in names}
