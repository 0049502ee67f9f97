"""BehaviorTree.CPP v4 XML both ways: every shipped tree survives YAML -> XML -> YAML."""

import xml.etree.ElementTree as ET

import pytest
import yaml

from tracer_bt.btcpp import XmlImportError, export_xml, import_xml
from tracer_bt.btcpp.importer import xml_to_trees
from tracer_bt.loader import load_tree
from tracer_bt.loader.resolve import list_trees

SHIPPED = sorted(list_trees())


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_tree_round_trips_with_its_subtrees(name):
    main, trees = xml_to_trees(export_xml(name), f"{name}.xml")
    assert main == name
    for tree_id, data in trees.items():
        assert data == yaml.safe_load(list_trees()[tree_id].read_text()), tree_id


def test_subtrees_stay_subtrees_with_their_own_behaviour_tree():
    doc = ET.fromstring(export_xml("fold_hoodie"))
    trees = {t.get("ID"): t for t in doc.findall("BehaviorTree")}
    assert set(trees) == {"fold_hoodie", "tacot"}
    (include,) = list(trees["fold_hoodie"])
    assert include.tag == "SubTree" and include.get("ID") == "tacot"
    assert len(list(trees["tacot"].iter())) > 90  # the universal tree, in its own tree


def test_ports_use_btcpp_type_spellings_and_have_descriptions():
    model = ET.fromstring(export_xml("tacot")).find("TreeNodesModel")
    types = {p.get("type") for p in model.iter() if p.tag.endswith("_port")}
    assert types <= {"std::string", "double", "int", "bool", "std::vector<std::string>"}
    assert {"std::string", "double", "int"} <= types
    ask = model.find("Action[@ID='Ask']")
    ports = {p.get("name"): p for p in ask}
    assert ports["key"].tag == "output_port"
    assert all((p.text or "").strip() for p in ports.values())
    feedback = {p.get("name"): p for p in model.find("Control[@ID='Feedback']")}
    assert feedback["max_attempts"].get("type") == "int"
    assert feedback["max_attempts"].get("default") == "3"


def test_import_writes_loadable_files(tmp_path):
    source = tmp_path / "hoodie.xml"
    source.write_text(export_xml("fold_hoodie"))
    written = import_xml(source, tmp_path / "hoodie.yaml")
    assert [p.name for p in written] == ["hoodie.yaml", "tacot.yaml"]
    loaded = load_tree(str(written[0]))
    assert loaded.name == "fold_hoodie"
    assert str(loaded.files[1]).endswith("tacot.yaml")  # the imported sibling, not the installed
    assert loaded.task.object == "cloth_hat"


GROOT2 = """<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="edited">
    <ReactiveSequence>
      <Ask question="Which object is this?" answers="towel;tissue" key="{category}"/>
      <Timeout msec="2500">
        <Check expr="category == &quot;towel&quot;"/>
      </Timeout>
      <RetryUntilSuccessful num_attempts="2">
        <Action ID="fake_move" _uid="7"/>
      </RetryUntilSuccessful>
    </ReactiveSequence>
  </BehaviorTree>
  <TreeNodesModel/>
</root>
"""


def test_a_groot2_file_without_tracer_metadata_imports():
    main, trees = xml_to_trees(GROOT2, "edited.xml")
    root = trees[main]["root"]["sequence"]
    assert root["memory"] is False
    ask, timeout, retry = root["children"]
    assert ask["ask"]["answers"] == ["towel", "tissue"]
    assert timeout["timeout"]["seconds"] == 2.5
    assert retry["retry"] == {"attempts": 2, "child": {"skill": {"skill": "fake_move"}}}
    assert trees[main]["blackboard"]["category"]["enum"] == ["towel", "tissue"]


@pytest.mark.parametrize(
    "body, message",
    [
        ('<Script code="x:=1"/>', "edited.xml:4: BT.CPP node 'Script' has no tracer-bt meaning"),
        ("<Inverter/>", "edited.xml:4: Inverter needs exactly one child, has 0"),
        ('<pick_plce pick="x"/>', "(did you mean 'pick_place'?)"),
        ("<Gate/>", "Gate is missing its 'condition' child"),
        ('<Timeout msec="soon"><Check expr="true"/></Timeout>', "Timeout needs an integer 'msec'"),
    ],
)
def test_nodes_without_meaning_are_named_with_their_line(body, message):
    text = f'<?xml version="1.0"?>\n<root BTCPP_format="4">\n<BehaviorTree ID="edited">\n{body}\n'
    text += "</BehaviorTree>\n</root>\n"
    with pytest.raises(XmlImportError) as caught:
        xml_to_trees(text, "edited.xml")
    assert message in str(caught.value)


def test_broken_documents_say_why():
    with pytest.raises(XmlImportError, match=r"x.xml:2: not well-formed XML"):
        xml_to_trees("<root>\n<BehaviorTree>", "x.xml")
    with pytest.raises(XmlImportError, match="reads version 4"):
        xml_to_trees('<root BTCPP_format="3"><BehaviorTree ID="a"/></root>', "x.xml")
    with pytest.raises(XmlImportError, match="no <BehaviorTree>"):
        xml_to_trees('<root BTCPP_format="4"/>', "x.xml")


def test_cli_show_import_validate(tmp_path, capsys):
    from tracer_bt.cli import main

    xml = tmp_path / "hoodie.xml"
    assert main(["show", "fold_hoodie", "-o", str(xml)]) == 0
    assert "<SubTree" in xml.read_text()
    assert main(["import", str(xml), "-o", str(tmp_path / "out" / "hoodie.yaml")]) == 0
    assert (tmp_path / "out" / "tacot.yaml").is_file()
    assert main(["validate", str(xml), str(tmp_path / "out" / "hoodie.yaml")]) == 0
    broken = tmp_path / "broken.xml"
    broken.write_text(xml.read_text().replace("tissue_pulled ==", "tisue_pulled ==", 1))
    capsys.readouterr()
    assert main(["validate", str(broken)]) == 1
    out = capsys.readouterr().out
    assert f"{broken}[tacot.yaml]:" in out and "did you mean 'tissue_pulled'?" in out
    assert "tracer-bt-xml-" not in out  # the scratch folder never shows
    assert main(["import", str(tmp_path / "missing.xml")]) == 2


@pytest.mark.parametrize("name", ["scripted_task.yaml", "slow_task.yaml"])
def test_test_trees_round_trip_in_the_loaders_yaml_dialect(name):
    from pathlib import Path

    from tracer_bt.btcpp.export import _read

    path = Path(__file__).parent / "data" / name
    main, trees = xml_to_trees(export_xml(path), "x.xml")
    assert trees[main] == _read(path)
