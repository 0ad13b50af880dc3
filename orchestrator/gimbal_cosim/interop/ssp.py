"""A scenario as an SSP 1.0 archive, for other co-simulation tools.

:func:`export_ssp` writes ``FILE.ssp``: ``SystemStructure.ssd`` and the FMUs
in ``resources/``. The SSD holds one component per instance (``source``
``resources/<fmu file>``), its connectors, the connections, a parameter
binding with the scenario's ``parameters`` and ``start`` values (an inline
``ssv:ParameterSet`` or ``resources/<instance>.ssv``), the units the
connectors use, the default experiment (start and stop time) and the step
sizes in the annotations libcosim reads: ``osp:FixedStepAlgorithm
baseStepSize`` in the default experiment and ``osp:StepSizeHint`` on each
component (namespace :data:`OSP_ANNOTATIONS`, annotation type
``com.opensimulationplatform``; libcosim's ``ssp_parser.cpp`` matches these
prefixes literally, so they are written with exactly the prefixes ``ssd``,
``ssc``, ``ssv`` and ``osp``). SSP 1.0 itself has no element for step
sizes, and fmpy.ssp reads none (``simulate_ssp`` takes one ``step_size``
argument): :func:`gimbal_cosim.interop.fmpy_ssp.run_fmpy_ssp` passes it the
base step from these annotations.

Connectors: the variables the scenario uses -- every connected input and
output, every recorded output and every bound parameter -- each typed as
SSP 1.0 types connectors (``ssc:Real unit=...``, ``ssc:Integer``,
``ssc:Boolean``, ``ssc:String``, ``ssc:Enumeration name=...`` naming an
``ssc:Enumeration`` of the SSD's ``ssd:Enumerations``, which lists its
items with their values). Parameter bindings carry every type; an
Enumeration value is bound as ``ssv:Integer``, the integer FMI 2.0 passes
(:mod:`.types`). What is left out is left out on purpose: fmpy.ssp sets
every declared input connector before every step, to 0.0 when nothing is
connected to it, which would override a start value (libcosim and SSP do
not need a connector to bind a value); and an output nothing reads needs no
connector, while declaring one is what makes a tool refuse the whole SSD
(libcosim 0.11 aborts on any ``ssc:Enumeration`` connector, fmpy.ssp 0.3
cannot read any ``ssc:String`` one; docs/INTEROP.md).

The SSD is validated against the SSP 1.0 schema files that fmpy ships
(``fmpy/ssp/schema``, XML Schema 1.0 with lxml); the SSD schema accepts an
inline parameter set laxly, so every ``ssv:ParameterSet``, inline or in an
``.ssv`` file, is validated against ``SystemStructureParameterValues.xsd``
as well. Nothing is written unless everything validates. Coupling is not
part of SSP: libcosim and fmpy.ssp both run Jacobi, the couplings of
:data:`gimbal_cosim.master.algorithms.COUPLINGS` marked ``same_as_libcosim``
(:func:`gimbal_cosim.interop.osp.coupling_note`, docs/INTEROP.md).
"""
import shutil
import zipfile
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

from gimbal_common.errors import GimbalCosimError

from ..master.values import items as enumeration_items
from .types import bound_values, typed_value, xml_value

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP_ANNOTATIONS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
OSP_ANNOTATION_TYPE = "com.opensimulationplatform"
NSMAP = {"ssd": SSD, "ssc": SSC, "ssv": SSV, "osp": OSP_ANNOTATIONS}

#: FMI 2.0 causality -> SSP connector kind (FMI 2.0: "the causality must match the kind").
_KINDS = {"input": "input", "output": "output", "parameter": "parameter",
          "calculatedParameter": "calculatedParameter"}
_INT32 = (-2**31, 2**31 - 1)


class SspError(GimbalCosimError, ValueError):
    """The system cannot be exported, or an SSP is invalid; ``problems`` lists every reason."""

    def __init__(self, problems, what="SSP"):
        self.problems = list(problems)
        n = len(self.problems)
        super().__init__(f"{what}: {n} problem{'s' if n != 1 else ''}:\n  " + "\n  ".join(self.problems))


def schema_dir():
    """The SSP 1.0 schema folder fmpy ships."""
    import fmpy.ssp
    return Path(fmpy.ssp.__file__).parent / "schema"


# ------------------------------------------------------------------ writing
def _double(x):
    """xs:double text: ``repr`` for finite values, INF / -INF / NaN otherwise."""
    return xml_value("Real", x)


def _q(prefix, name):
    return f"{{{NSMAP[prefix]}}}{name}"


def _unit_of(var):
    return var.unit or (var.declaredType.unit if var.declaredType is not None else None)


def _sources(system):
    """``{fmu path: "resources/<name>.fmu"}``; two different files of one name get a suffix."""
    sources, taken = {}, set()
    for inst in system.instances.values():
        fmu = Path(inst.spec.fmu).resolve()
        if fmu in sources:
            continue
        name, n = fmu.name, 1
        while name in taken:
            n += 1
            name = f"{fmu.stem}_{n}{fmu.suffix}"
        taken.add(name)
        sources[fmu] = f"resources/{name}"
    return sources


#: FMI 2.0 type -> the ``ssv:`` element of its binding (an Enumeration binds its integer).
_SSV_TYPES = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean", "String": "String",
              "Enumeration": "Integer"}


def _parameter_set(etree, name, values, variables, problems, where):
    """An ``ssv:ParameterSet`` element for ``{variable: value}``."""
    ps = etree.Element(_q("ssv", "ParameterSet"), nsmap={"ssv": SSV}, version="1.0", name=name)
    params = etree.SubElement(ps, _q("ssv", "Parameters"))
    for var_name, value in values.items():
        var = variables[var_name]
        try:
            value = typed_value(var, value)
        except ValueError as exc:
            problems.append(f"{where}.{var_name}: {exc}")
            continue
        if var.type in ("Integer", "Enumeration") and not _INT32[0] <= value <= _INT32[1]:
            problems.append(f"{where}.{var_name}: {value} does not fit SSP's 32-bit Integer")
            continue
        p = etree.SubElement(params, _q("ssv", "Parameter"), name=var_name)
        etree.SubElement(p, _q("ssv", _SSV_TYPES[var.type]), value=xml_value(var.type, value))
    return ps


def _enumeration(enumerations, var):
    """The SSD's name for ``var``'s enumeration type, registered in ``enumerations``.

    ``{name: ((item, value), ...)}``. Types are told apart by their items, as
    connections are (:func:`gimbal_cosim.scenario.system.connection_problem`):
    two FMUs' types with the same items are one SSD enumeration, named after
    the first; a type of a name already taken with other items gets a suffix,
    as two FMU files of one name do.
    """
    items = tuple(sorted(enumeration_items(var).items(), key=lambda item: item[1]))
    for name, known in enumerations.items():
        if known == items:
            return name
    base = var.declaredType.name
    name, n = base, 1
    while name in enumerations:
        n += 1
        name = f"{base}_{n}"
    enumerations[name] = items
    return name


def _connectors(etree, comp, inst, declared, units, enumerations, problems):
    """``ssd:Connectors`` of a component; the units and enumerations used go into ``units``
    and ``enumerations``."""
    conns = etree.SubElement(comp, _q("ssd", "Connectors"))
    for v in declared:
        c = etree.SubElement(conns, _q("ssd", "Connector"), name=v.name, kind=_KINDS[v.causality])
        if v.description:
            c.set("description", v.description)
        if v.type == "Real":
            t = etree.SubElement(c, _q("ssc", "Real"))
            unit = _unit_of(v)
            base = _base_unit(inst.md, unit)
            if unit and base is not None:  # a unit the FMU does not define is left out
                t.set("unit", unit)
                first = units.setdefault(unit, (base, inst.spec.fmu))
                if first[0] != base:
                    problems.append(f"unit {unit!r} means different things in {Path(first[1]).name} "
                                    f"and {Path(inst.spec.fmu).name}")
        elif v.type == "Enumeration":
            etree.SubElement(c, _q("ssc", "Enumeration"), name=_enumeration(enumerations, v))
        else:  # Integer, Boolean, String
            etree.SubElement(c, _q("ssc", v.type))


def _used(system):
    """``(connected inputs, outputs that are connected or recorded)``, as ``{(instance, variable)}``."""
    sc = system.scenario
    return {c.dst for c in sc.connections}, {c.src for c in sc.connections} | set(system.recorded)


def _component(etree, elements, name, inst, source, used, separate_ssv, units, enumerations, ssv_files,
               problems):
    """One ``ssd:Component``: connectors, parameter binding, step size hint."""
    from .osp import libcosim_seconds

    spec = inst.spec
    comp = etree.SubElement(elements, _q("ssd", "Component"), name=name, source=source,
                            type="application/x-fmu-sharedlibrary")
    values = bound_values(inst)
    connected_in, read_out = used
    declared = [v for v in inst.md.modelVariables
                if (v.causality == "output" and (name, v.name) in read_out)
                or (v.causality == "input" and (name, v.name) in connected_in)
                or (v.causality == "parameter" and v.name in values)]
    if declared:
        _connectors(etree, comp, inst, declared, units, enumerations, problems)
    if values:
        bindings = etree.SubElement(comp, _q("ssd", "ParameterBindings"))
        ps = _parameter_set(etree, name, values, inst.variables, problems, f"instances.{name}")
        if separate_ssv:
            path = f"resources/{name}.ssv"
            etree.SubElement(bindings, _q("ssd", "ParameterBinding"), source=path)
            ssv_files[path] = etree.tostring(ps, xml_declaration=True, encoding="UTF-8", pretty_print=True)
        else:
            binding = etree.SubElement(bindings, _q("ssd", "ParameterBinding"))
            etree.SubElement(binding, _q("ssd", "ParameterValues")).append(ps)
    ann = etree.SubElement(etree.SubElement(comp, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                           type=OSP_ANNOTATION_TYPE)
    etree.SubElement(ann, _q("osp", "StepSizeHint"), value=libcosim_seconds(spec.step_ns))


def ssd_documents(system, separate_ssv=False):
    """The SSD and the ``.ssv`` files of a resolved system, as bytes.

    Parameters
    ----------
    system : gimbal_cosim.scenario.system.System
    separate_ssv : bool
        Parameter values in ``resources/<instance>.ssv`` files instead of inline.

    Returns
    -------
    ssd : bytes
        ``SystemStructure.ssd``.
    ssv : dict
        ``{archive path: bytes}`` of the ``.ssv`` files (empty when inline).
    sources : dict
        ``{FMU path: archive path}``.

    Raises
    ------
    SspError
        Every variable or value SSP or libcosim cannot carry.
    """
    from lxml import etree

    from .osp import libcosim_seconds

    sc = system.scenario
    problems, units, enumerations, ssv_files = [], {}, {}, {}
    sources = _sources(system)
    used = _used(system)
    root = etree.Element(_q("ssd", "SystemStructureDescription"), nsmap=NSMAP, version="1.0",
                         name=sc.path.stem, generationTool=f"gimbal-cosim {_version()}",
                         generationDateAndTime=datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"))
    sys_el = etree.SubElement(root, _q("ssd", "System"), name=sc.path.stem)
    if sc.description:
        root.set("description", sc.description)
        sys_el.set("description", sc.description)
    elements = etree.SubElement(sys_el, _q("ssd", "Elements"))
    for name, inst in system.instances.items():
        _component(etree, elements, name, inst, sources[Path(inst.spec.fmu).resolve()], used,
                   separate_ssv, units, enumerations, ssv_files, problems)
    if sc.connections:
        cons = etree.SubElement(sys_el, _q("ssd", "Connections"))
        for c in sc.connections:
            etree.SubElement(cons, _q("ssd", "Connection"), startElement=c.src[0], startConnector=c.src[1],
                             endElement=c.dst[0], endConnector=c.dst[1])
    if enumerations:
        e_el = etree.SubElement(root, _q("ssd", "Enumerations"))
        for enum, items in enumerations.items():
            e = etree.SubElement(e_el, _q("ssc", "Enumeration"), name=enum)
            for item, value in items:
                etree.SubElement(e, _q("ssc", "Item"), name=item, value=str(value))
    if units:
        u_el = etree.SubElement(root, _q("ssd", "Units"))
        for unit, ((exps, factor, offset), _fmu) in sorted(units.items()):
            u = etree.SubElement(u_el, _q("ssc", "Unit"), name=unit)
            b = etree.SubElement(u, _q("ssc", "BaseUnit"), **{k: str(e) for k, e in exps if e})
            if factor != 1.0:
                b.set("factor", _double(factor))
            if offset != 0.0:
                b.set("offset", _double(offset))
    de = etree.SubElement(root, _q("ssd", "DefaultExperiment"), startTime=_double(sc.start_time),
                          stopTime=_double(sc.stop_time))
    ann = etree.SubElement(etree.SubElement(de, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                           type=OSP_ANNOTATION_TYPE)
    etree.SubElement(etree.SubElement(ann, _q("osp", "Algorithm")), _q("osp", "FixedStepAlgorithm"),
                     baseStepSize=libcosim_seconds(system.base_ns))
    if problems:
        raise SspError(problems, f"{sc.path.name} cannot be exported as SSP")
    ssd = etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)
    return ssd, ssv_files, sources


_BASE_EXPONENTS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def _base_unit(md, unit):
    """``((exponent pairs), factor, offset)`` of ``unit`` in the model description, or None."""
    for u in md.unitDefinitions or ():
        if u.name == unit and u.baseUnit is not None:
            b = u.baseUnit
            return tuple((k, int(getattr(b, k) or 0)) for k in _BASE_EXPONENTS), float(b.factor), float(b.offset)
    return None


def _version():
    from importlib import metadata
    try:
        return metadata.version("gimbal-cosim")
    except metadata.PackageNotFoundError:  # pragma: no cover - running from a checkout
        return "unknown"


# --------------------------------------------------------------- validation
def _schema(name):
    from lxml import etree
    return etree.XMLSchema(etree.parse(str(schema_dir() / name)))


def validate_ssd(ssd, ssv=None):
    """Validate an SSD, its inline parameter sets and its ``.ssv`` files.

    Against fmpy's SSP 1.0 schemas: ``SystemStructureDescription.xsd`` for
    the SSD, ``SystemStructureParameterValues.xsd`` for every
    ``ssv:ParameterSet`` (inline ones too: the SSD schema lets any content
    through there) and every ``.ssv`` file; then, once the schemas pass,
    the references the standard requires and no schema checks (units,
    enumerations and connections, :func:`_reference_problems`).

    Parameters
    ----------
    ssd : bytes
    ssv : dict, optional
        ``{archive path: bytes}``.

    Raises
    ------
    SspError
        Every schema violation, with the document and line.
    """
    from lxml import etree

    problems = []
    doc = etree.fromstring(ssd)
    ssd_schema, ssv_schema = _schema("SystemStructureDescription.xsd"), _schema("SystemStructureParameterValues.xsd")
    if not ssd_schema.validate(doc):
        problems += [f"SystemStructure.ssd:{e.line}: {e.message}" for e in ssd_schema.error_log]
    for ps in doc.iter(_q("ssv", "ParameterSet")):
        inline = etree.fromstring(etree.tostring(ps))
        if not ssv_schema.validate(inline):
            problems += [f"SystemStructure.ssd:{ps.sourceline} (inline parameter set {ps.get('name')}): {e.message}"
                         for e in ssv_schema.error_log]
    for path, data in (ssv or {}).items():
        if not ssv_schema.validate(etree.fromstring(data)):
            problems += [f"{path}:{e.line}: {e.message}" for e in ssv_schema.error_log]
    if not problems:
        problems += _reference_problems(doc)
    if problems:
        raise SspError(problems, "the SSD does not conform to the SSP 1.0 schema")


def _reference_problems(doc):
    """What SSP 1.0 requires of an SSD's references and the schema cannot check.

    A Real connector's ``unit`` names an ``ssc:Unit`` of ``ssd:Units`` and an
    Enumeration connector's ``name`` an ``ssc:Enumeration`` of
    ``ssd:Enumerations`` (SSP 1.0, ``ssc:GTypeChoice``); a connection joins
    existing connectors of one type (the same enumeration for Enumerations),
    from an output to an input between components.
    """
    ns = NSMAP
    units = {u.get("name") for u in doc.findall("ssd:Units/ssc:Unit", ns)}
    enums = {e.get("name") for e in doc.findall("ssd:Enumerations/ssc:Enumeration", ns)}
    problems, connectors = [], {}
    for comp in doc.iterfind(".//ssd:Component", ns):
        for k in comp.findall("ssd:Connectors/ssd:Connector", ns):
            t = k[0]
            kind = t.tag.split("}")[1]
            ref = t.get("name") if kind == "Enumeration" else t.get("unit")
            where = f"SystemStructure.ssd:{k.sourceline}: connector {comp.get('name')}.{k.get('name')}"
            if kind == "Real" and ref is not None and ref not in units:
                problems.append(f"{where}: unit {ref!r} is not defined in ssd:Units")
            if kind == "Enumeration" and ref not in enums:
                problems.append(f"{where}: enumeration {ref!r} is not defined in ssd:Enumerations")
            connectors[(comp.get("name"), k.get("name"))] = (k.get("kind"), kind, ref if kind == "Enumeration" else None)
    for c in doc.iterfind(".//ssd:Connection", ns):
        a, b = (c.get("startElement"), c.get("startConnector")), (c.get("endElement"), c.get("endConnector"))
        where = f"SystemStructure.ssd:{c.sourceline}: connection {a[0]}.{a[1]} -> {b[0]}.{b[1]}"
        missing = [f"{e}.{n}" for e, n in (a, b) if (e, n) not in connectors]
        if missing:
            problems.append(f"{where}: no connector {' or '.join(missing)}")
            continue
        (ka, ta, ea), (kb, tb, eb) = connectors[a], connectors[b]
        if (ta, ea) != (tb, eb):
            problems.append(f"{where}: joins a {ta}{f' ({ea})' if ea else ''} connector to a "
                            f"{tb}{f' ({eb})' if eb else ''} one")
        if (ka, kb) != ("output", "input"):
            problems.append(f"{where}: runs from a connector of kind {ka} to one of kind {kb}, "
                            "not from an output to an input")
    return problems


def validate_ssp(path):
    """Validate the SSD and ``.ssv`` files inside an ``.ssp`` archive (:func:`validate_ssd`)."""
    with zipfile.ZipFile(path) as z:
        ssv = {n: z.read(n) for n in z.namelist() if n.endswith(".ssv")}
        validate_ssd(z.read("SystemStructure.ssd"), ssv)


# ------------------------------------------------------------------ export
def export_ssp(system, path, separate_ssv=False):
    """Write a resolved system as an SSP 1.0 archive.

    Parameters
    ----------
    system : gimbal_cosim.scenario.system.System
        String parameters holding ``${out}`` (an output directory) should
        be substituted first (``runner.substitute_out_dir``).
    path : str or Path
        The ``.ssp`` file to write.
    separate_ssv : bool
        Parameter values in ``resources/<instance>.ssv`` files.

    Returns
    -------
    Path
        The archive written.

    Raises
    ------
    SspError
        The system cannot be exported or the SSD would not validate;
        nothing is written then.
    """
    ssd, ssv, sources = ssd_documents(system, separate_ssv)
    validate_ssd(ssd, ssv)
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    try:
        with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as z:
            z.writestr("SystemStructure.ssd", ssd)
            for fmu, arc in sources.items():
                z.write(fmu, arc, compress_type=zipfile.ZIP_STORED)  # an FMU is a zip already
            for arc, data in ssv.items():
                z.writestr(arc, data)
        shutil.move(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


# ------------------------------------------------------------------ reading
@dataclass
class SspComponent:
    """A component as the SSD describes it."""

    name: str
    source: str
    step: float                       # osp:StepSizeHint, s (None if absent)
    connectors: dict                  # name -> (kind, type, unit of a Real or name of an Enumeration)
    parameters: dict                  # name -> value (Python type from the ssv type)


@dataclass
class SspDescription:
    """What :func:`read_ssp` found in an archive's SSD."""

    name: str
    start_time: float
    stop_time: float
    base_step: float                  # osp:FixedStepAlgorithm baseStepSize, s (None if absent)
    components: dict = field(default_factory=dict)
    connections: list = field(default_factory=list)   # [((element, connector), (element, connector))]
    enumerations: dict = field(default_factory=dict)  # name -> {item: value}


def _ssv_value(el):
    kind = el.tag.split("}")[1]
    v = el.get("value")
    if kind == "Real":
        return float(v)
    if kind == "Integer":
        return int(v)
    if kind == "Boolean":
        return v in ("true", "1")
    return v


def read_ssp(path):
    """Read back the SSD (validated first) of an ``.ssp`` archive.

    Returns
    -------
    SspDescription
    """
    from lxml import etree

    validate_ssp(path)
    with zipfile.ZipFile(path) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
        ns = NSMAP
        system = root.find("ssd:System", ns)
        de = root.find("ssd:DefaultExperiment", ns)
        base = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/"
                         "osp:FixedStepAlgorithm", ns)
        out = SspDescription(
            name=root.get("name"),
            start_time=float(de.get("startTime", 0.0)) if de is not None else 0.0,
            stop_time=float(de.get("stopTime")) if de is not None and de.get("stopTime") else None,
            base_step=float(base.get("baseStepSize")) if base is not None else None)
        for c in system.findall("ssd:Elements/ssd:Component", ns):
            connectors = {}
            for k in c.findall("ssd:Connectors/ssd:Connector", ns):
                t = k[0] if len(k) else None
                kind = t.tag.split("}")[1] if t is not None else None
                connectors[k.get("name")] = (k.get("kind"), kind,
                                             t.get("name" if kind == "Enumeration" else "unit")
                                             if t is not None else None)
            params = {}
            for b in c.findall("ssd:ParameterBindings/ssd:ParameterBinding", ns):
                if b.get("source"):
                    ps = etree.fromstring(z.read(b.get("source")))
                else:
                    ps = b.find("ssd:ParameterValues/ssv:ParameterSet", ns)
                for p in ps.findall("ssv:Parameters/ssv:Parameter", ns):
                    params[p.get("name")] = _ssv_value(p[0])
            hint = c.find("ssd:Annotations/ssc:Annotation/osp:StepSizeHint", ns)
            out.components[c.get("name")] = SspComponent(c.get("name"), c.get("source"),
                                                         float(hint.get("value")) if hint is not None else None,
                                                         connectors, params)
        for e in root.findall("ssd:Enumerations/ssc:Enumeration", ns):
            out.enumerations[e.get("name")] = {i.get("name"): int(i.get("value")) for i in e.findall("ssc:Item", ns)}
        for k in system.findall("ssd:Connections/ssd:Connection", ns):
            out.connections.append(((k.get("startElement"), k.get("startConnector")),
                                    (k.get("endElement"), k.get("endConnector"))))
    return out


__all__ = ["export_ssp", "ssd_documents", "validate_ssd", "validate_ssp", "read_ssp", "SspDescription",
           "SspComponent", "SspError", "OSP_ANNOTATIONS", "schema_dir"]
