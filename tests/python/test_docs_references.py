"""Every file, command, option and `--set` name the docs mention exists.

Reads README.md, presets/README.md and every docs/*.md, and checks:
* every repository path they name (in `code` or a [link](target)) exists in the repository (a
  `*` matches as a glob; paths under target/ and results/ are build outputs and are not checked);
* every `python -m quartercar <command> ...` they show names a command of the CLI's own parser
  and only options of that command;
* every `--set NAME=VALUE` they show names a parameter the command takes: a variable of the
  damper FMU or a vehicle parameter of the rig (with a corner or axle prefix where it has one).
The test's own checks are shown to fail on a planted stale name.
"""
import pathlib
import re
import sys
import zipfile
import xml.etree.ElementTree as ET

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", ROOT / "presets" / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
#: Top-level entries of the repository a path may start with (others are not paths of ours).
TOP = {p.name for p in ROOT.iterdir() if not p.name.startswith(".")} | {".ci"}
#: Words the docs use as placeholders (presets/NAME.ssv, --set KEY=VALUE).
PLACEHOLDERS = {"NAME", "KEY", "VALUE", "FILE", "DIR", "PATH", "CSV", "OUT", "N", "CASE"}
GENERATED = ("target/", "results/", ".venv", "fuzz/target", "fuzz/corpus-work", "fuzz/artifacts")

_CODE = re.compile(r"`([^`\n]+)`")
_LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)]*)?\)")
_PATH = re.compile(r"(?<![\w./-])(\.?[A-Za-z0-9_.-]+(?:/[A-Za-z0-9_.*{}-]+)+/?)")


def _texts():
    for doc in DOCS:
        yield doc, doc.read_text()


def _rel(doc: pathlib.Path) -> str:
    return str(doc.relative_to(ROOT)) if doc.is_relative_to(ROOT) else str(doc)


def _paths(doc: pathlib.Path, text: str):
    """(named path, resolved candidates) of every repository path the doc names."""
    found = []
    for span in _CODE.findall(text):
        for m in _PATH.finditer(span):
            found.append((m.group(1), [ROOT / m.group(1)]))
    for target in _LINK.findall(text):
        if re.match(r"[a-z]+://|mailto:", target):
            continue
        found.append((target, [doc.parent / target, ROOT / target]))
    out = []
    for name, cands in found:
        rel = name.lstrip("./") if name.startswith("./") else name
        first = rel.split("/")[0]
        if first not in TOP and not name.startswith(("../", "docs/", "./")):
            if not any(c.resolve().is_relative_to(ROOT) and (c.parent.exists()) for c in cands[1:]):
                continue
        if rel.startswith(GENERATED) or "{" in rel or "<" in rel:
            continue
        if any(part.split(".")[0] in PLACEHOLDERS for part in rel.split("/")):
            continue
        out.append((name, cands))
    return out


def _exists(cand: pathlib.Path) -> bool:
    s = str(cand)
    if "*" in s:
        base = pathlib.Path(s.split("*")[0]).parent
        return bool(list(base.glob(str(cand.relative_to(base))))) if base.exists() else False
    return cand.exists()


def missing_paths():
    bad = []
    for doc, text in _texts():
        for name, cands in _paths(doc, text):
            if not any(_exists(c) for c in cands):
                bad.append(f"{_rel(doc)}: {name}")
    return sorted(set(bad))


def _parser():
    sys.path.insert(0, str(ROOT / "rig"))
    from quartercar.cli import build_parser
    return build_parser()


def _subparsers(ap):
    import argparse
    for a in ap._actions:
        if isinstance(a, argparse._SubParsersAction):
            return a.choices
    raise AssertionError("the CLI has no commands")


def _commands(text):
    """Every `... -m quartercar <command> <args>` in a code span or a fenced block line."""
    lines = _CODE.findall(text) + [ln for ln in text.splitlines() if "-m quartercar" in ln]
    for ln in lines:
        for m in re.finditer(r"-m quartercar\s+([\w-]+)((?:\s+(?!\||&&|;|#|>)[^\s|;&#>`]+)*)", ln):
            yield m.group(1), m.group(2).split()


def bad_commands(ap=None):
    ap = ap or _parser()
    subs = _subparsers(ap)
    bad = []
    for doc, text in _texts():
        for cmd, args in _commands(text):
            where = f"{_rel(doc)}: quartercar {cmd}"
            if cmd not in subs:
                if cmd not in ("-h", "--help", "COMMAND", "CMD"):
                    bad.append(f"{where}: no such command (commands: {', '.join(subs)})")
                continue
            opts = {o for a in subs[cmd]._actions for o in a.option_strings}
            for a in args:
                if a.startswith("--"):
                    opt = a.split("=", 1)[0]
                    if opt not in opts and not opt.endswith("..."):
                        bad.append(f"{where}: no option {opt}")
    return sorted(set(bad))


def _fmu_variables():
    fmu = ROOT / "target" / "fmu" / "HydraulicDamper.fmu"
    if not fmu.is_file():
        pytest.skip("no built FMU (scripts/setup.sh builds it)")
    with zipfile.ZipFile(fmu) as z:
        md = ET.fromstring(z.read("modelDescription.xml"))
    return {v.get("name") for v in md.iter("ScalarVariable")}


def _vehicle_names():
    sys.path.insert(0, str(ROOT / "rig"))
    import dataclasses
    import importlib
    import pkgutil
    import quartercar
    names = set()
    mods = [importlib.import_module(f"quartercar.{m.name}") for m in pkgutil.iter_modules(quartercar.__path__)
            if m.name in ("model", "vehicle", "vehicle_params")]
    for mod in mods:
        for obj in vars(mod).values():
            if dataclasses.is_dataclass(obj) and isinstance(obj, type):
                names |= {f.name for f in dataclasses.fields(obj)}
    return names


def bad_set_names(known=None):
    known = known if known is not None else _fmu_variables() | _vehicle_names()
    bad = []
    for doc, text in _texts():
        spans = _CODE.findall(text) + [ln for ln in text.splitlines() if "--set" in ln]
        for span in spans:
            for m in re.finditer(r"--set\s+([A-Za-z_][\w.]*)=", span):
                name = m.group(1)
                if name in PLACEHOLDERS:
                    continue
                base = name.split(".", 1)[1] if "." in name else name
                if name not in known and base not in known and name.rstrip("_") not in known:
                    bad.append(f"{_rel(doc)}: --set {name}=")
    return sorted(set(bad))


def test_every_path_the_docs_name_exists():
    assert missing_paths() == []


def test_every_cli_command_and_option_the_docs_show_exists():
    assert bad_commands() == []


def test_every_set_name_the_docs_show_is_a_parameter():
    assert bad_set_names() == []


def test_the_checks_catch_a_stale_name(tmp_path, monkeypatch):
    """A doc that names a file, a command, an option and a parameter that do not exist fails all three."""
    doc = tmp_path / "stale.md"
    doc.write_text("Run `scripts/no_such_script.sh`, see [the notes](docs/no-such-notes.md), then\n"
                   "`PYTHONPATH=rig .venv/bin/python -m quartercar sweep --no-such-option 3`,\n"
                   "`python -m quartercar no-such-command`, and `--set no_such_parameter=1`.\n")
    monkeypatch.setattr(sys.modules[__name__], "DOCS", [doc])
    monkeypatch.setattr(sys.modules[__name__], "ROOT", ROOT)
    paths = missing_paths()
    assert any("scripts/no_such_script.sh" in p for p in paths) and any("no-such-notes.md" in p for p in paths)
    cmds = bad_commands()
    assert any("no option --no-such-option" in c for c in cmds) and any("no-such-command" in c for c in cmds)
    assert bad_set_names(known={"nu", "m_s"}) == [f"{doc.relative_to(ROOT) if doc.is_relative_to(ROOT) else doc}: --set no_such_parameter="] or \
        any("no_such_parameter" in b for b in bad_set_names(known={"nu", "m_s"}))


#: README.md starts a user in a page; the reference material lives in docs/ (issue 22).
README_MAX_LINES = 320


def readme_problems(readme: str, docs: list) -> list:
    """What keeps README.md from being a one-page start: too long, or a docs/*.md file that its
    docs index (the table under "## Documentation") does not link."""
    bad = []
    n = len(readme.splitlines())
    if n > README_MAX_LINES:
        bad.append(f"README.md has {n} lines, more than {README_MAX_LINES}")
    if "\n## Documentation" not in readme:
        return bad + ["README.md has no '## Documentation' index"]
    index = readme.split("\n## Documentation", 1)[1].split("\n## ", 1)[0]
    linked = set(re.findall(r"^\| \[[^\]]*\]\(docs/([^)#\s]+\.md)\) \| \S", index, flags=re.M))
    for name in docs:
        if name not in linked:
            bad.append(f"README.md's docs index does not name docs/{name}")
    for name in sorted(linked - set(docs)):
        bad.append(f"README.md's docs index names docs/{name}, which does not exist")
    return bad


def test_readme_is_a_page_and_indexes_every_doc():
    docs = sorted(p.name for p in (ROOT / "docs").glob("*.md"))
    assert len(docs) >= 10
    assert readme_problems((ROOT / "README.md").read_text(), docs) == []


def test_readme_check_catches_a_long_readme_and_an_unindexed_doc():
    index = "# X\n\n## Documentation\n\n| doc | what |\n|---|---|\n| [docs/a.md](docs/a.md) | the a |\n"
    assert readme_problems(index, ["a.md"]) == []
    assert readme_problems(index, ["a.md", "b.md"]) == ["README.md's docs index does not name docs/b.md"]
    assert readme_problems(index, []) == ["README.md's docs index names docs/a.md, which does not exist"]
    long = index + "line\n" * README_MAX_LINES
    assert readme_problems(long, ["a.md"]) == [f"README.md has {len(long.splitlines())} lines, more than {README_MAX_LINES}"]
    assert readme_problems("# X\n", ["a.md"]) == ["README.md has no '## Documentation' index"]
