"""BehaviorTree.CPP v4 XML (the format Groot2 opens and saves), both ways, at the file level.

:func:`export_xml` writes a tree file and every subtree it includes as one BT.CPP document:
each tree its own ``<BehaviorTree>``, includes as ``<SubTree ID=...>``, tracer-bt's node kinds
as custom nodes declared with typed, documented ports in ``<TreeNodesModel>``.
:func:`import_xml` reads such a document (one that Groot2 saved included) back into tree files.
The two are inverse on every shipped tree (a test checks YAML -> XML -> YAML).
"""

from tracer_bt.btcpp.export import export_xml
from tracer_bt.btcpp.importer import XmlImportError, import_xml, xml_to_yaml_text

__all__ = ["XmlImportError", "export_xml", "import_xml", "xml_to_yaml_text"]
