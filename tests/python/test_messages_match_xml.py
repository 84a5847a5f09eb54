"""Every FMU message that names a modelDescription.xml attribute or element says what the XML says.

The reference is the modelDescription.xml inside each built FMU (target/fmu/HydraulicDamper.fmu,
HydraulicDamper-fmi3.fmu and QuarterCarBody.fmu, rendered by the `modelDescription` crate), read
here with xml.etree; no value is copied into this file. Two checks:

- the messages themselves: each situation in which the damper FMUs explain a refusal by their
  modelDescription.xml (an unsupported mode or feature, an array of the wrong length) is brought
  about through the C ABI, and every claim its message makes about the XML (`attribute = value`,
  `attribute is absent`, `no <Element>`, a count "(numberOfEventIndicators in ...)" or
  "(the <Element> ... in ...)") is checked against that FMU's XML; each message must make at least
  one such claim, so that a reworded message cannot pass by saying nothing;
- the sources: every string literal of the FMUs' Rust sources that states `attribute = value` or
  `attribute is absent` for an attribute of the interface elements of the XML it describes
  (fmi3/ → the FMI 3.0 XML, fmi2/ and model/ → both damper XMLs, vehicle-fmu/ → QuarterCarBody, fullcar-fmu/ → FullCarBody)
  is checked the same way, which also covers messages no call can provoke (QuarterCarBody's
  "maxOutputDerivativeOrder = 0": the layer's order check refuses first).

`test_the_checker_catches_a_contradiction` plants the message this file was written against
(issue 19: "hasEventMode is absent" while the XML says hasEventMode="false") and the wrong values
of a count and a flag, and requires the checker to refuse each.
"""
import ctypes as C
import pathlib
import re
import xml.etree.ElementTree as ET
import zipfile

import pytest

import fmu_ctypes as fc
import fmu_ctypes_me as fme

ROOT = pathlib.Path(__file__).resolve().parents[2]
OK, ERROR = fc.OK, fc.ERROR

# ---- the XML and the claims ---------------------------------------------------------------------


def read_xml(fmu: pathlib.Path) -> ET.Element:
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


#: `name = value` (a flag or a number), `name is absent`, `no <Element>`, and counts:
#: "the model has N ... (attr in modelDescription.xml)", "the model has N ... (the <Element> ...".
CLAIM = re.compile(r"\b([a-z][A-Za-z]+) = (true|false|\d+)\b")
ABSENT = re.compile(r"\b([a-z][A-Za-z]+) is absent\b")
NO_ELEMENT = re.compile(r"\bno <([A-Za-z]+)>")
NO_VARIABLE = re.compile(r"\bno variable has ([a-z][A-Za-z]+) = (true|false)\b")
COUNT_ATTR = re.compile(r"the model has (\d+) [^(]*\(([a-z][A-Za-z]+) in modelDescription\.xml\)")
COUNT_ELEMENT = re.compile(r"the model has (\d+) [^(]*\(the <([A-Za-z]+)>")


def interface_elements(xml: ET.Element, interface: str | None):
    """The `<CoSimulation>` / `<ModelExchange>` element(s) a message is about (None: both)."""
    names = ["CoSimulation", "ModelExchange"] if interface is None else [interface]
    return [e for n in names for e in xml.findall(n)]


def count_of(xml: ET.Element, element: str) -> int:
    """How many things the element counts: FMI 2.0 `<Derivatives>` lists `<Unknown>`s; an FMI 3.0
    `<ModelStructure>` lists one element per state derivative / event indicator."""
    ms = xml.find("ModelStructure")
    if element == "Derivatives":
        d = ms.find("Derivatives")
        return 0 if d is None else len(d.findall("Unknown"))
    return len(ms.findall(element))


def variables(xml: ET.Element):
    mv = xml.find("ModelVariables")
    return list(mv)


def check_text(text: str, xml: ET.Element, interface: str | None) -> tuple[int, list[str]]:
    """The claims `text` makes about `xml` (for the given interface): (number checked, the ones
    that contradict the XML). Names that are no attribute of the interface elements or the root
    (function arguments such as eventModeUsed or nEventIndicators) are not claims about the XML."""
    elements = interface_elements(xml, interface)
    checked, wrong = 0, []
    negated = {(m.start(1), m.group(1)) for m in NO_VARIABLE.finditer(text)}
    for m in NO_VARIABLE.finditer(text):
        checked += 1
        name, value = m.groups()
        has = [v.get("name") for v in variables(xml) if v.get(name, "false") == value]
        if has:
            wrong.append(f"{m.group(0)!r}, but {has} have {name}={value!r}")
    for m in CLAIM.finditer(text):
        name, value = m.groups()
        if (m.start(1), name) in negated:
            continue
        owners = [e for e in elements if name in e.attrib] or ([xml] if name in xml.attrib else [])
        if not owners:
            continue
        checked += 1
        for e in owners:
            if e.get(name) != value:
                wrong.append(f"{m.group(0)!r}, but <{e.tag}> has {name}={e.get(name)!r}")
    for m in ABSENT.finditer(text):
        checked += 1
        name = m.group(1)
        for e in elements + [xml]:
            if name in e.attrib:
                wrong.append(f"{m.group(0)!r}, but <{e.tag}> has {name}={e.get(name)!r}")
    for m in NO_ELEMENT.finditer(text):
        checked += 1
        if xml.find(".//" + m.group(1)) is not None:
            wrong.append(f"{m.group(0)!r}, but the XML has a <{m.group(1)}>")
    for m in COUNT_ATTR.finditer(text):
        checked += 1
        n, name = m.groups()
        if xml.get(name) != n:
            wrong.append(f"{m.group(0)!r}, but {name}={xml.get(name)!r}")
    for m in COUNT_ELEMENT.finditer(text):
        checked += 1
        n, element = m.groups()
        if count_of(xml, element) != int(n):
            wrong.append(f"{m.group(0)!r}, but the XML has {count_of(xml, element)} ({element})")
    return checked, wrong


# ---- fixtures -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fmus(hd_fmu_path):
    d = hd_fmu_path.parent
    paths = {"fmi2": hd_fmu_path, "fmi3": d / "HydraulicDamper-fmi3.fmu", "qcb": d / "QuarterCarBody.fmu",
             "fcb": d / "FullCarBody.fmu"}
    for p in paths.values():
        assert p.is_file(), f"{p} missing (cargo run -q -p build-fmu --release)"
    return paths


@pytest.fixture(scope="module")
def xmls(fmus):
    return {k: read_xml(p) for k, p in fmus.items()}


@pytest.fixture(scope="module")
def libs(fmus, tmp_path_factory):
    out = {}
    d = fc.extract_fmu(fmus["fmi2"], tmp_path_factory.mktemp("fmi2"))
    out["fmi2"] = fme.Library(fc.shared_object(d))
    d = fc.extract_fmu(fmus["fmi3"], tmp_path_factory.mktemp("fmi3"))
    out["fmi3"] = C.CDLL(str(d / "binaries" / "x86_64-linux" / "HydraulicDamper.so"))
    return out


# ---- provoking the messages ---------------------------------------------------------------------

LOGGER3 = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)


class Fmi3:
    """The few FMI 3.0 calls this file makes, with a logger recording the messages."""

    def __init__(self, lib, token: bytes):
        self.L, self.token, self.log = lib, token, []
        self.cb = LOGGER3(lambda env, st, cat, msg: self.log.append(msg.decode()))
        L = lib
        L.fmi3InstantiateCoSimulation.restype = C.c_void_p
        L.fmi3InstantiateCoSimulation.argtypes = [
            C.c_char_p, C.c_char_p, C.c_char_p, C.c_bool, C.c_bool, C.c_bool, C.c_bool,
            C.POINTER(C.c_uint32), C.c_size_t, C.c_void_p, LOGGER3, C.c_void_p]
        L.fmi3InstantiateModelExchange.restype = C.c_void_p
        L.fmi3InstantiateModelExchange.argtypes = [
            C.c_char_p, C.c_char_p, C.c_char_p, C.c_bool, C.c_bool, C.c_void_p, LOGGER3]
        L.fmi3InstantiateScheduledExecution.restype = C.c_void_p
        L.fmi3InstantiateScheduledExecution.argtypes = [
            C.c_char_p, C.c_char_p, C.c_char_p, C.c_bool, C.c_bool, C.c_void_p, LOGGER3,
            C.c_void_p, C.c_void_p, C.c_void_p]
        L.fmi3FreeInstance.argtypes = [C.c_void_p]
        L.fmi3FreeInstance.restype = None
        L.fmi3EnterInitializationMode.argtypes = [C.c_void_p, C.c_bool, C.c_double, C.c_double,
                                                  C.c_bool, C.c_double]
        for f in ("ExitInitializationMode", "EvaluateDiscreteStates", "EnterContinuousTimeMode"):
            getattr(L, "fmi3" + f).argtypes = [C.c_void_p]
        for f in ("GetEventIndicators", "GetContinuousStates", "GetContinuousStateDerivatives",
                  "GetNominalsOfContinuousStates", "SetContinuousStates"):
            getattr(L, "fmi3" + f).argtypes = [C.c_void_p, C.POINTER(C.c_double), C.c_size_t]

    def cs(self, event_mode=False, required=()):
        req = (C.c_uint32 * max(len(required), 1))(*required)
        return self.L.fmi3InstantiateCoSimulation(b"m", self.token, None, False, False, event_mode,
                                                  False, req, len(required), None, self.cb, None)

    def me(self):
        return self.L.fmi3InstantiateModelExchange(b"m", self.token, None, False, False, None, self.cb)

    def last(self):
        assert self.log, "no message"
        return self.log[-1]


def fmi3_messages(lib, xml):
    """(situation, interface, message) of each FMI 3.0 refusal that cites the XML."""
    f = Fmi3(lib, xml.get("instantiationToken").encode())
    out = []
    assert not f.cs(event_mode=True)
    out.append(("fmi3InstantiateCoSimulation(eventModeUsed = true)", "CoSimulation", f.last()))
    assert not f.cs(required=[10])
    out.append(("fmi3InstantiateCoSimulation(nRequiredIntermediateVariables = 1)", "CoSimulation",
                f.last()))
    assert not f.L.fmi3InstantiateScheduledExecution(b"m", f.token, None, False, False, None, f.cb,
                                                     None, None, None)
    out.append(("fmi3InstantiateScheduledExecution", None, f.last()))
    h = f.me()
    assert h
    assert f.L.fmi3EvaluateDiscreteStates(h) == ERROR
    out.append(("fmi3EvaluateDiscreteStates", "ModelExchange", f.last()))
    f.L.fmi3FreeInstance(h)
    n_z = count_of(xml, "EventIndicator")
    n_x = count_of(xml, "ContinuousStateDerivative")
    for func, n in (("GetEventIndicators", n_z + 1), ("GetContinuousStates", n_x + 1),
                    ("GetContinuousStateDerivatives", n_x + 2),
                    ("GetNominalsOfContinuousStates", n_x + 1), ("SetContinuousStates", n_x + 1)):
        h = f.me()
        assert h
        try:
            assert f.L.fmi3EnterInitializationMode(h, False, 0.0, 0.0, False, 0.0) == OK, f.log
            assert f.L.fmi3ExitInitializationMode(h) == OK, f.log
            assert f.L.fmi3EnterContinuousTimeMode(h) == OK, f.log
            buf = (C.c_double * n)()
            assert getattr(f.L, "fmi3" + func)(h, buf, n) == ERROR
            out.append((f"fmi3{func}(n = {n})", "ModelExchange", f.last()))
        finally:
            f.L.fmi3FreeInstance(h)
    return out


def fmi2_messages(lib, xml):
    n_z = int(xml.get("numberOfEventIndicators"))
    n_x = count_of(xml, "Derivatives")
    out = []
    for func, n in (("get_event_indicators", n_z + 1), ("get_continuous_states", n_x + 1),
                    ("get_derivatives", n_x + 2), ("get_nominals", n_x + 1)):
        m = fme.Model(lib, xml.get("guid"))
        try:
            m.goto_me("ContinuousTimeMode")
            st, _ = getattr(m, func)(n)
            assert st == ERROR, m.log
            out.append((f"fmi2 {func}(n = {n})", "ModelExchange", m.log[-1][2]))
        finally:
            m.free()
    return out


def all_messages(libs, xmls):
    return ([("fmi3", *m) for m in fmi3_messages(libs["fmi3"], xmls["fmi3"])]
            + [("fmi2", *m) for m in fmi2_messages(libs["fmi2"], xmls["fmi2"])])


# ---- the tests ----------------------------------------------------------------------------------


def test_every_refusal_that_cites_the_xml_says_what_the_xml_says(libs, xmls):
    msgs = all_messages(libs, xmls)
    assert len(msgs) == 9 + 4
    failures = []
    for key, situation, interface, text in msgs:
        checked, wrong = check_text(text, xmls[key], interface)
        if checked == 0:
            failures.append(f"{situation}: no claim about the XML in {text!r}")
        failures += [f"{situation}: {w} (message {text!r})" for w in wrong]
    assert not failures, "\n".join(failures)


def test_the_fmi3_event_mode_refusal_names_has_event_mode(libs, xmls):
    # The message of issue 19, with the attribute it must name.
    f = Fmi3(libs["fmi3"], xmls["fmi3"].get("instantiationToken").encode())
    assert not f.cs(event_mode=True)
    assert "hasEventMode = " + xmls["fmi3"].find("CoSimulation").get("hasEventMode") in f.last()


# The sources: which XML each directory's messages describe.
SOURCE_XML = {
    "fmi-layer/src/fmi3": ["fmi3"],
    "fmi-layer/src/fmi2": ["fmi2"],
    "fmi-layer/src/model": ["fmi2", "fmi3"],
    "fmu-src/src/model": ["fmi2", "fmi3"],
    "vehicle-fmu/src": ["qcb"],
    "fullcar-fmu/src": ["fcb"],
}
LITERAL = re.compile(r'"((?:[^"\\\n]|\\.)*)"')


def string_literals(src: str):
    """The string literals of Rust source, outside comments (a small scanner: strings, char
    literals and comments; raw strings are not used for messages here)."""
    out, i, n = [], 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith("//", i):
            i = src.find("\n", i)
            i = n if i < 0 else i
        elif src.startswith("/*", i):
            i = src.find("*/", i + 2)
            i = n if i < 0 else i + 2
        elif c == "'":
            m = re.compile(r"'(?:\\.|[^\\'])'").match(src, i)
            i = m.end() if m else i + 1
        elif c == '"':
            j = i + 1
            while j < n and src[j] != '"':
                j += 2 if src[j] == "\\" else 1
            out.append(src[i + 1:j])
            i = j + 1
        else:
            i += 1
    return out


def test_every_message_in_the_sources_that_states_an_xml_attribute_matches_the_xml(xmls):
    failures, checked = [], {}
    for rel, keys in SOURCE_XML.items():
        for path in sorted((ROOT / rel).rglob("*.rs")):
            if "test" in path.name:
                continue
            for lit in string_literals(path.read_text()):
                for key in keys:
                    xml = xmls[key]
                    n, wrong = check_text(lit, xml, None)
                    if n:
                        checked[(path.relative_to(ROOT).as_posix(), lit)] = n
                    failures += [f"{path.relative_to(ROOT)} ({key}): {w}" for w in wrong]
    assert not failures, "\n".join(failures)
    # Not vacuous: the scanner sees the messages provoked above.
    cited = " ".join(lit for (_, lit) in checked)
    for needle in ("hasEventMode = ", "providesIntermediateUpdate = ", "providesEvaluateDiscreteStates = ",
                   "maxOutputDerivativeOrder = ", "no <ScheduledExecution>"):
        assert needle in cited, (needle, sorted(checked))


def test_the_checker_catches_a_contradiction(xmls):
    x3, x2 = xmls["fmi3"], xmls["fmi2"]
    old = ("eventModeUsed = true, but this FMU has no event mode in Co-Simulation (hasEventMode is "
           "absent): the valve switches inside fmi3DoStep")
    n, wrong = check_text(old, x3, "CoSimulation")
    assert n == 1 and len(wrong) == 1 and "hasEventMode" in wrong[0]
    flipped = "not supported (providesEvaluateDiscreteStates = true)"
    assert check_text(flipped, x3, "ModelExchange")[1]
    nz = int(x2.get("numberOfEventIndicators"))
    count = f"ni = 9, but the model has {nz + 1} event indicators (numberOfEventIndicators in modelDescription.xml)"
    assert check_text(count, x2, "ModelExchange")[1]
    fmi2_words = "nx = 9, but the model has 1 continuous states (the <Derivatives> of modelDescription.xml)"
    assert check_text(fmi2_words, x3, "ModelExchange")[1], "FMI 3.0 has no <Derivatives>"
    assert check_text("no <CoSimulation> in modelDescription.xml", x3, None)[1]
    # and the right statements pass
    assert check_text(f"ni = 9, but the model has {nz} event indicators (numberOfEventIndicators in "
                      "modelDescription.xml)", x2, "ModelExchange") == (1, [])
