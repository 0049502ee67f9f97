"""BehaviorTree.CPP v4 XML -> tree files, for documents exported here and edited in Groot2.

Each ``<BehaviorTree>`` becomes one tree file; ``<SubTree ID=...>`` becomes ``subtree: {tree:
ID}`` (the imported files are written side by side, and a name finds its sibling file first).
BT.CPP's composites and decorators map back by semantics; tracer-bt's custom nodes by their
ports. A document that Groot2 saved without tracer-bt's ``_``-attributes still imports: the
keys that ``Ask`` nodes write are declared with their answers as the enum. A node with no
tracer-bt meaning is an error that names it, its line and the nodes that are understood.
"""

from __future__ import annotations

import json
import pathlib
import xml.etree.ElementTree as ET
from typing import Any
from xml.parsers import expat

import yaml

from tracer_bt.btcpp.spelling import CUSTOM, MEMORY_TAGS, decode
from tracer_bt.errors import TracerError, did_you_mean
from tracer_bt.loader.schema import NODE_KINDS

__all__ = ["XmlImportError", "import_xml", "xml_to_trees", "xml_to_yaml_text"]

_COMPOSITES = {tag: key for key, tag in MEMORY_TAGS.items()}
_CUSTOM_KINDS = {tag: kind for kind, (tag, _) in CUSTOM.items()}
_DECORATORS = {"RetryUntilSuccessful": "retry", "Timeout": "timeout", "Inverter": "inverter",
               "RunOnce": "oneshot"}  # fmt: skip
#: Groot2's generic spellings: ``<Action ID="pick_place"/>`` is ``<pick_place/>``.
_GENERIC = ("Action", "Condition", "Control", "Decorator", "SubTreePlus")
#: Attributes BT.CPP or Groot2 add that carry no tracer-bt meaning.
_IGNORED = {"_autoremap", "_uid", "_fullpath"}


class XmlImportError(TracerError):
    """A BT.CPP document that does not map onto tracer-bt trees (the message names the line).

    Attributes:
        file: the document as the user named it.
        line: 1-based line of the offending element (0 when unknown).
        detail: what is wrong, without the location.
    """

    def __init__(self, file: str, line: int, detail: str):
        self.file, self.line, self.detail = file, line, detail
        super().__init__(f"{file}:{line}: {detail}" if line else f"{file}: {detail}")


def _parse(text: str, file: str) -> tuple[ET.Element, dict[int, int]]:
    """The document and the source line of each element (by ``id(element)``)."""
    builder = ET.TreeBuilder()
    parser = expat.ParserCreate()
    lines: dict[int, int] = {}

    def start(tag: str, attrs: dict[str, str]) -> None:
        lines[id(builder.start(tag, attrs))] = parser.CurrentLineNumber

    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(text, True)
    except expat.ExpatError as exc:
        raise XmlImportError(file, exc.lineno, f"not well-formed XML: {exc}") from None
    return builder.close(), lines


class _Reader:
    def __init__(
        self,
        file: str,
        lines: dict[int, int],
        skills: dict[str, Any],
        params: dict[str, dict[str, Any]],
    ):
        self.file = file
        self.lines = lines
        self.skills = skills
        self.params = params  # tree ID -> its declared params (for typing SubTree values)
        self.asked: dict[str, list[str]] = {}

    def fail(self, element: ET.Element, message: str) -> XmlImportError:
        return XmlImportError(self.file, self.lines.get(id(element), 0), message)

    def node(self, element: ET.Element) -> dict[str, Any]:
        tag = element.tag
        if tag in _GENERIC and "ID" in element.attrib:
            tag = element.attrib["ID"]
        attrs = {k: v for k, v in element.attrib.items() if k not in _IGNORED and k != "ID"}
        fields: dict[str, Any] = {}
        if "name" in attrs:
            fields["name"] = attrs.pop("name")
        children = list(element)
        if tag in _COMPOSITES:
            kind, memory = _COMPOSITES[tag]
            fields |= {"memory": memory, "children": [self.node(c) for c in children]}
            return {kind: fields}
        if tag == "Parallel":
            count = int(attrs.get("success_count", "-1"))
            on_all = count < 0 or count >= len(children)
            fields["policy"] = "success_on_all" if on_all else "success_on_one"
            if attrs.get("_synchronise") == "false":
                fields["synchronise"] = False
            fields["children"] = [self.node(c) for c in children]
            return {"parallel": fields}
        if tag in _DECORATORS:
            return self._decorator(element, _DECORATORS[tag], attrs, fields, children)
        if tag == "SubTree":
            return self._subtree(element, attrs, fields)
        if tag in _CUSTOM_KINDS:
            return self._custom(element, _CUSTOM_KINDS[tag], attrs, fields, children)
        if tag in self.skills:
            if children:
                raise self.fail(element, f"skill {tag!r} is a leaf but has child nodes")
            return self._skill(tag, attrs, fields)
        known = [*_COMPOSITES, "Parallel", *_DECORATORS, "SubTree", *_CUSTOM_KINDS, *self.skills]
        hint = did_you_mean(tag, known)
        raise self.fail(
            element,
            f"BT.CPP node {tag!r} has no tracer-bt meaning"
            + (f" ({hint})" if hint else "")
            + "; understood: BT.CPP's Sequence, ReactiveSequence, Fallback, ReactiveFallback, "
            "Parallel, RetryUntilSuccessful, Timeout, Inverter, RunOnce, SubTree, tracer-bt's "
            "Layer, Gate, Feedback, Ask, Check, and the registered skills (tracer-bt skills)",
        )

    def _decorator(
        self,
        element: ET.Element,
        kind: str,
        attrs: dict[str, str],
        fields: dict[str, Any],
        children: list[ET.Element],
    ) -> dict[str, Any]:
        if len(children) != 1:
            raise self.fail(element, f"{element.tag} needs exactly one child, has {len(children)}")
        try:
            if kind == "retry":
                fields["attempts"] = int(attrs["num_attempts"])
            elif kind == "timeout":
                fields["seconds"] = int(attrs["msec"]) / 1000.0
        except (KeyError, ValueError):
            port = "num_attempts" if kind == "retry" else "msec"
            raise self.fail(element, f"{element.tag} needs an integer {port!r}") from None
        if kind == "oneshot" and "_policy" in attrs:
            fields["policy"] = attrs["_policy"]
        fields["child"] = self.node(children[0])
        return {kind: fields}

    def _subtree(
        self, element: ET.Element, attrs: dict[str, str], fields: dict[str, Any]
    ) -> dict[str, Any]:
        tree_id = element.attrib.get("ID")
        if not tree_id:
            raise self.fail(element, "SubTree needs an ID (the included tree's name)")
        fields["tree"] = attrs.pop("_tree", tree_id)
        declared = self.params.get(tree_id, {})
        values = {
            key: decode(text, str(declared.get(key, {}).get("type", "any")))
            for key, text in attrs.items()
            if not key.startswith("_")
        }
        if values:
            fields["params"] = values
        return {"subtree": fields}

    def _custom(
        self,
        element: ET.Element,
        kind: str,
        attrs: dict[str, str],
        fields: dict[str, Any],
        children: list[ET.Element],
    ) -> dict[str, Any]:
        queue = list(children)
        for name, spec in NODE_KINDS[kind].items():
            if name == "name":
                continue
            if spec.type == "nodes":
                fields[name] = [self.node(c) for c in queue]
                queue = []
            elif spec.type == "node" or (spec.type == "expr_or_node" and name not in attrs):
                if not queue:
                    if spec.required:
                        raise self.fail(element, f"{element.tag} is missing its {name!r} child")
                    continue
                fields[name] = self.node(queue.pop(0))
            elif name in attrs:
                text = attrs.pop(name)
                if kind == "ask" and name == "key":
                    text = text.strip("{}")
                fields[name] = decode(text, spec.type)
        if queue:
            extra = len(queue)
            raise self.fail(element, f"{element.tag} has {extra} more child node(s) than it takes")
        if kind == "ask" and "key" in fields:
            self.asked[str(fields["key"])] = list(fields.get("answers") or [])
        return {kind: fields}

    def _skill(self, tag: str, attrs: dict[str, str], fields: dict[str, Any]) -> dict[str, Any]:
        from tracer_bt.registry import skill_info

        types = {p.name: p.type for p in skill_info(self.skills[tag]).params}
        fields["skill"] = tag
        values = {
            k: decode(v, types.get(k, "any")) for k, v in attrs.items() if not k.startswith("_")
        }
        if values:
            fields["params"] = values
        return {"skill": fields}


def _json_attr(element: ET.Element, key: str, reader: _Reader) -> Any:
    text = element.attrib.get(key)
    if text is None:
        return None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise reader.fail(element, f"{key} is not valid JSON ({exc.msg})") from None


def _model_params(root: ET.Element) -> dict[str, dict[str, Any]]:
    """Subtree params declared as ``<SubTree ID=..>`` ports in ``<TreeNodesModel>`` (Groot2)."""
    found: dict[str, dict[str, Any]] = {}
    for model in root.iter("TreeNodesModel"):
        for sub in model.iter("SubTree"):
            ports: dict[str, dict[str, Any]] = {}
            for port in sub:
                spec: dict[str, Any] = {"type": "str"}
                if "default" in port.attrib:
                    spec["default"] = port.attrib["default"]
                description = (port.text or "").strip()
                if description:
                    spec["description"] = description
                ports[port.attrib.get("name", "")] = spec
            found[sub.attrib.get("ID", "")] = ports
    return found


def xml_to_trees(text: str, file: str = "<xml>") -> tuple[str, dict[str, dict[str, Any]]]:
    """The main tree's ID and every ``<BehaviorTree>`` as a tree-file mapping, by ID.

    Raises:
        XmlImportError: for XML that is not a BT.CPP v4 document of tracer-bt's node kinds.
    """
    from tracer_bt.loader.skills import default_skills

    root, lines = _parse(text, file)
    if root.tag != "root":
        raise XmlImportError(file, 1, f"a BT.CPP document starts with <root>, not <{root.tag}>")
    if root.attrib.get("BTCPP_format", "4") != "4":
        version = root.attrib["BTCPP_format"]
        raise XmlImportError(file, 1, f"BTCPP_format={version!r}; tracer-bt reads version 4")
    trees = root.findall("BehaviorTree")
    if not trees:
        raise XmlImportError(file, 0, "no <BehaviorTree> in the document")
    reader = _Reader(file, lines, dict(default_skills()), {})
    declared = {t.attrib.get("ID", ""): _json_attr(t, "_params", reader) for t in trees}
    model = _model_params(root)
    params = {
        key: value if value is not None else model.get(key, {}) for key, value in declared.items()
    }
    reader.params = params
    out: dict[str, dict[str, Any]] = {}
    for tree in trees:
        tree_id = tree.attrib.get("ID")
        if not tree_id:
            raise reader.fail(tree, "<BehaviorTree> needs an ID")
        body = list(tree)
        if len(body) != 1:
            raise reader.fail(
                tree, f"<BehaviorTree ID={tree_id!r}> needs one root node, has {len(body)}"
            )
        reader.asked = {}
        data: dict[str, Any] = {"tree": tree_id}
        if tree.attrib.get("_description"):
            data["description"] = tree.attrib["_description"]
        if params.get(tree_id):
            data["params"] = params[tree_id]
        node = reader.node(body[0])
        blackboard = _json_attr(tree, "_blackboard", reader)
        if blackboard is None and reader.asked:  # a Groot2 file: declare what the asks write
            blackboard = {
                key: {"type": "str", "default": None, "enum": answers}
                for key, answers in reader.asked.items()
            }
        if blackboard is not None:
            data["blackboard"] = blackboard
        task = _json_attr(tree, "_task", reader)
        if task is not None:
            data["task"] = task
        data["root"] = node
        out[tree_id] = data
    main = root.attrib.get("main_tree_to_execute") or trees[0].attrib["ID"]
    if main not in out:
        raise XmlImportError(file, 1, f"main_tree_to_execute={main!r} names no <BehaviorTree>")
    return main, out


def xml_to_yaml_text(text: str, file: str = "<xml>") -> tuple[str, dict[str, str]]:
    """Like :func:`xml_to_trees`, each tree as YAML text (a header line says where it came from)."""
    main, trees = xml_to_trees(text, file)
    header = (
        f"# Imported from {pathlib.Path(file).name} (BehaviorTree.CPP v4) by tracer-bt import.\n"
    )
    return main, {
        tree_id: header + yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=100)
        for tree_id, data in trees.items()
    }


def import_xml(
    path: str | pathlib.Path, out: str | pathlib.Path | None = None
) -> list[pathlib.Path]:
    """Write the document's trees as YAML files; returns them, the main tree first.

    Args:
        path: the BT.CPP XML file.
        out: the main tree's YAML file (default: beside ``path``, named by the tree's ID).
            The other trees are written beside it as ``<ID>.yaml``, where a subtree reference
            by name finds them first.
    """
    path = pathlib.Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise XmlImportError(str(path), 0, f"cannot read the file: {exc}") from None
    main, texts = xml_to_yaml_text(text, str(path))
    target = pathlib.Path(out) if out else path.with_name(f"{main}.yaml")
    written = []
    target.parent.mkdir(parents=True, exist_ok=True)
    for tree_id, body in sorted(texts.items(), key=lambda item: item[0] != main):
        file = target if tree_id == main else target.with_name(f"{tree_id}.yaml")
        file.write_text(body, encoding="utf-8")
        written.append(file)
    return written
