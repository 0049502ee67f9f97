"""``tracer-bt schema``: write the tree files' JSON Schema with every installed skill in it.

The committed ``tracer_bt/schema.json`` knows tracer-bt's own skills; a project with plug-in
skills regenerates its copy with this verb so that the editor completes the plug-ins' skill
names and ``params`` as well. Only argparse is imported until the verb runs.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["add_schema_verb", "cmd_schema"]

_EPILOG = """examples:
  tracer-bt schema -o schema.json         every installed skill (plug-ins included)
  tracer-bt schema                        print it
then start a tree file with
  # yaml-language-server: $schema=schema.json"""


def add_schema_verb(sub: Any) -> None:
    """Add ``schema`` to the sub-command parsers ``sub``."""
    p = sub.add_parser(
        "schema",
        help="write the JSON Schema of tree files (editor completion)",
        description="Write the JSON Schema of tree files for editors (yaml-language-server): "
        "node kinds, the installed skills and each one's params (types, allowed values, "
        "defaults, docs), objects, measures, affordances and VLM topics.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("-o", "--output", help="write to this file (default: stdout)")


def cmd_schema(args: argparse.Namespace) -> int:
    """Generate the schema with :func:`~tracer_bt.loader.default_skills` (plug-ins included)."""
    from tracer_bt.loader import default_skills
    from tracer_bt.loader.jsonschema import schema_text
    from tracer_bt.result import EXIT_OK

    skills = default_skills()
    text = schema_text(skills)
    if not args.output:
        sys.stdout.write(text)
        return EXIT_OK
    with open(args.output, "w", encoding="utf-8") as f:
        f.write(text)
    print(f"wrote {args.output} ({len(skills)} skills: {', '.join(sorted(skills))})")
    return EXIT_OK
